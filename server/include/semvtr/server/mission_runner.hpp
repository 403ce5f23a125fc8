#pragma once
// The mission runner: owns the Mission and everything a mission decides. It waits for the
// take-off before a teach or repeat starts, writes the route being taught (its writer thread,
// its metadata), chooses each command (the mission's, the stick's within the deadman, or hover)
// and refuses what cannot be done now with a MissionError. What it sees and does goes to its
// MissionObserver: the operator's log, and each step with a typed snapshot to publish.
//
// Thread-safe: the control loop calls step() and the API the orders; all state is under one
// short lock, and the disk work of a teach's start happens outside it.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "semvtr/core/experience.hpp"
#include "semvtr/core/mission.hpp"
#include "semvtr/drone/simulator_control.hpp"
#include "semvtr/drone/vehicle.hpp"
#include "semvtr/server/pipeline_config.hpp"
#include "semvtr/storage/flight_store.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr::server {

namespace detail {
class RouteRecorder;
}

// An order the mission runner cannot carry out now, and why in words for the operator. The API maps
// each kind to its HTTP status and error code (one function, in the API layer).
struct MissionError : std::runtime_error {
  enum class Kind {
    invalid,      // the order itself is wrong: a bad route id or configuration
    not_found,    // what it names is not there: the route, the simulator
    conflict,     // not in this state: a mission under way or starting, the link down, not flying, emergency
    unavailable,  // the server is shutting down: no new orders
  };
  MissionError(Kind kind, const std::string& message) : std::runtime_error(message), kind(kind) {}
  Kind kind;
};

enum class Pilot { none, manual, autopilot };
std::string_view to_string(Pilot pilot);

// What the runner reports of itself, as plain values: the body of GET /api/status and of the
// state stream before the wire codec renders it (docs/api.md).
struct MissionSnapshot {
  MissionState state = MissionState::idle;
  std::string reason;                   // why it finished or aborted; empty otherwise
  Pilot pilot = Pilot::none;            // of the teach flying or starting
  std::optional<std::string> starting;  // "teach" or "repeat" until the mission is under way
  std::optional<RouteManifest> route;   // being taught or repeated, or the last one
  std::int64_t keyframes_queued = 0;    // of the route being taught, waiting for the disk
  std::optional<double> elapsed_s;      // since take-off, while active
  // Of the repeat (also once finished): the keyframe it is at, the last match's score, progress.
  std::optional<std::int32_t> keyframe;
  bool localized = false;
  std::optional<double> score, progress;
  // The last repeat finished and was not kept: keep_last_repeat can keep it as an experience.
  bool experience_to_keep = false;

  Telemetry telemetry;
  std::optional<Pose> pose;  // of the last frame, when known
  std::string description;   // the drone's
  bool simulator = false;
  CameraSize camera;
};

// Who decided the last command sent.
enum class CommandSource { mission, manual, autopilot, hover };
std::string_view to_string(CommandSource source);

// One step of the runner, as the live streams see it (valid during on_step only).
struct StepView {
  const Frame& frame;
  const std::vector<Detection>* detections;  // none: this frame had no detections
  const std::optional<Mission::Step>& step;  // this frame's observation, if the mission made one
  bool state_changed;                        // the mission's state or reason changed
  CommandSource source;                      // of `command`, the last one sent
  const VelocityCommand& command;
  const ControlOutput* control;                      // the repeat's control terms behind `command`
  const Mission& mission;                            // its filter, and its repeater while repeating
  const std::optional<RouteManifest>& route;         // being taught or repeated, or the last one
  const std::function<MissionSnapshot()>& snapshot;  // built only when asked
};

class MissionObserver {
 public:
  virtual ~MissionObserver() = default;
  // A line of the operator's log. From any thread, often under the runner's lock: never blocks.
  virtual void on_log(const std::string& level, const std::string& message) = 0;
  // After each step, under the runner's lock: never blocks.
  virtual void on_step(const StepView& view) = 0;
  // The route library changed: `change` is "created" (a teach began it), "saved", "renamed" or
  // "deleted". From any thread, often under the runner's lock: never blocks.
  virtual void on_routes_changed(std::string_view change, const std::string& route_id) = 0;
};

class MissionRunner {
 public:
  using Clock = std::chrono::steady_clock;

  // The simulator's controls (the autopilot, reset) are the vehicle's own, when it has them.
  MissionRunner(std::shared_ptr<Vehicle> vehicle, RouteStore& store, PipelineConfig config,
                std::unique_ptr<MissionObserver> observer);
  virtual ~MissionRunner();  // finish_writes()
  MissionRunner(const MissionRunner&) = delete;
  MissionRunner& operator=(const MissionRunner&) = delete;

  // Orders: MissionError when not possible now.
  // teach creates the route folder outside the lock (the tick never waits on that disk work);
  // meanwhile other missions are refused, and a stop, land or emergency cancels the teach, which
  // then removes its new route and throws.
  RouteManifest teach(const std::string& name, Pilot pilot);
  RouteManifest stop_teach();
  // `approve`, when given, sees the loaded route and the repeat's configuration before the
  // repeat starts (outside the lock); false refuses it and repeat returns false (the route audit
  // asking the operator to confirm).
  using RepeatApproval = std::function<bool(const Route& route, const Config& config)>;
  // The repeat reads the route's experiences too; with keep_experience, a repeat that finishes
  // is kept as a new one (RouteStore::keep_experience, aligned by its matches), and every repeat
  // of a route with experiences counts their use (RouteStore::record_experience_use).
  bool repeat(const std::string& route_id, const std::optional<std::string>& profile,
              const nlohmann::json& config_patch, const RepeatApproval& approve = {}, bool keep_experience = false);
  // Keeps the last repeat, finished and not kept yet, as an experience of route_id (the
  // console's button after it): MissionError conflict when there is none of that route (none
  // flown, it did not finish, it was kept, or another mission began since).
  ExperienceInfo keep_last_repeat(const std::string& route_id);
  void stop_mission(const std::string& reason);
  void takeoff();
  void land();
  void emergency();
  void stick(const VelocityCommand& command);
  void reset_simulator();
  // The library's orders, each told to the observer: the store's StoreError when it cannot; a
  // route being taught or repeated cannot be deleted (MissionError conflict).
  RouteManifest rename_route(const std::string& route_id, const std::string& name);
  void delete_route(const std::string& route_id);
  // Stops any mission, hovers, lands and waits until landed (or `timeout`).
  void shutdown_flight(std::chrono::milliseconds timeout);

  MissionSnapshot snapshot() const;
  bool route_in_use(const std::string& route_id) const;
  const SimulatorControl* simulator() const { return simulator_; }  // none with a real drone
  CameraSize camera() const { return camera_; }
  std::string describe() const { return description_; }
  const PipelineConfig& config() const { return config_; }
  // The recorded flights (DATA/flights/), and the id of the one being recorded, if any.
  const FlightStore& flights() const { return flights_; }
  std::optional<std::string> recording_flight() const;

 protected:  // for the control loop that drives the runner
  // The control loop, once a frame (an empty Frame with the telemetry when none came in time):
  // starts a pending mission, feeds the Mission, sends the command, tells the observer.
  void step(const Frame& frame, const std::vector<Detection>* detections);
  // The control loop's step threw: stops the mission (a teach is aborted, keeping what is on
  // disk), hovers, and tells the operator (the same fault at most every few seconds).
  void on_fault(const std::string& what) noexcept;
  // Waits (bounded) for the routes being closed, then joins every writer thread.
  void finish_writes();

 private:
  struct Pending;
  struct Closing;
  // A teach whose route folder teach() is creating outside the lock: other missions wait for it.
  struct StartingTeach {
    std::string route_id;                  // empty until the id is chosen
    std::optional<std::string> cancelled;  // a stop meanwhile: why (the teach then does not start)
  };

  void observe_locked(const Frame& frame, const std::vector<Detection>& detections, std::optional<Mission::Step>& step);
  void choose_command_locked(const std::optional<Mission::Step>& step);
  void report_step_locked(const Frame& frame, const std::vector<Detection>* detections,
                          const std::optional<Mission::Step>& step);
  void start_pending_locked(const Telemetry& telemetry);
  void finish_teach_locked(const std::string& why);
  void abort_teach_locked(const std::string& fault);
  void end_teach_locked(const Route& route, const std::string& why, nlohmann::json metadata);
  void record_keyframe_locked(const Keyframe& keyframe, const cv::Mat& image);
  void poll_recorder_locked();
  void close_route_locked(nlohmann::json metadata, const std::string& why, std::vector<BlindStretch> blind);
  void collect_closed_locked();
  void report_closed_locked(const Closing& closing);
  RouteManifest wait_route_closed(std::unique_lock<std::mutex>& lock);
  std::int64_t kept_keyframes_locked() const;
  void send_command_locked(const VelocityCommand& command, CommandSource source);
  void stop_mission_locked(const std::string& reason);
  void stop_mission_safely_locked(const std::string& reason) noexcept;
  void land_locked(const std::string& reason);
  void land_on_low_battery_locked();
  void report_fault_locked(const std::string& reason);
  void log(const std::string& level, const std::string& message);
  void log_fault(const std::string& message) noexcept;
  void ensure_taking_orders_locked() const;
  void ensure_state_known_locked() const;
  void ensure_idle_locked() const;
  void ensure_no_mission_locked() const;
  void ensure_can_teach_locked(Pilot pilot) const;
  std::pair<std::string, std::unique_ptr<RouteWriter>> create_route(const std::string& name);
  RouteManifest start_teach_locked(const std::string& id, const std::string& name, Pilot pilot,
                                   std::unique_ptr<RouteWriter> writer);
  void discard_new_route(std::unique_ptr<RouteWriter> writer, const std::string& route_id) noexcept;
  bool manual_allowed_locked() const;
  MissionSnapshot snapshot_locked() const;
  // The flight recording (flight_recording.cpp): started with the mission, one tick per
  // observation, ended when the mission is no longer active. A failing disk only stops it.
  void start_flight_locked(FlightKind kind, const Config& config, const Pending& pending);
  void record_tick_locked(const Frame& frame, const std::vector<Detection>& detections, const VehicleState& vehicle,
                          const Mission::Step& step);
  void end_flight_locked();
  // The repeat as an experience (experience_recording.cpp): its matches recorded each
  // observation; when it ends, its use counted and, finished and asked for, kept.
  void record_experience_locked(const Frame& frame, const VehicleState& vehicle, const Mission::Step& step);
  void end_experience_locked();

  std::shared_ptr<Vehicle> vehicle_;
  RouteStore& store_;
  const PipelineConfig config_;
  SimulatorControl* const simulator_;  // the vehicle's, none without a simulator
  const std::unique_ptr<MissionObserver> observer_;
  const CameraSize camera_;
  const std::string description_;

  mutable std::mutex mutex_;  // everything below
  Mission mission_;
  Pilot pilot_ = Pilot::none;
  std::unique_ptr<Pending> pending_;  // waiting for the take-off
  std::optional<StartingTeach> starting_teach_;
  std::shared_ptr<detail::RouteRecorder> recorder_;  // the route being taught (or about to be)
  std::vector<Closing> closing_;                     // routes whose writer thread is still writing the manifest
  bool shutting_down_ = false;                       // no new orders: only stop, land and emergency
  struct FaultReport {                               // the last control loop fault told to the operator
    std::string what;
    Clock::time_point at{};
    int repeats = 0;
  } fault_report_;
  std::optional<RouteManifest> route_;  // being taught or repeated, or the last one
  std::optional<Clock::time_point> mission_start_;
  std::optional<Pose> last_pose_;  // of the teach's last observation, for its length
  double teach_length_m_ = 0;
  VelocityCommand stick_, last_command_;
  CommandSource last_source_ = CommandSource::hover;
  bool hold_commands_ = false;  // after land/emergency: send nothing until the next take-off
  Clock::time_point stick_time_{};
  Telemetry telemetry_;
  std::optional<Mission::Step> last_step_;
  std::optional<MatchResult> last_match_;             // of the last observation, for the status
  std::optional<Pose> pose_;                          // of the last frame, when known
  MissionState reported_state_ = MissionState::idle;  // as the last step told the observer
  std::string reported_reason_;
  FlightStore flights_;
  std::unique_ptr<FlightRecorder> flight_;         // the mission's, while it is active
  bool keep_experience_ = false;                   // of the repeat ordered last
  std::optional<ExperienceRecorder> experience_;   // the repeat's, while it is active
  std::vector<std::string> experience_ids_;        // the experiences it loaded, in order
  std::optional<Experience> finished_experience_;  // the last repeat's, finished and not kept
  nlohmann::json experience_conditions() const;    // what a kept experience says it was flown with
};

}  // namespace semvtr::server
