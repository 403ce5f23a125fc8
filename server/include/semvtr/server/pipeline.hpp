#pragma once
// The mission pipeline: one thread at the camera rate that pulls frames from the vehicle, gets
// their detections (from the frame, else from the detector), feeds the Mission, sends the
// command, records keyframes while teaching and publishes the live streams to the hub.
// Commands from the API (teach, repeat, stop, sticks...) are thread-safe calls that only touch
// state under a short lock; the loop never waits on a network client.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "semvtr/core/config.hpp"
#include "semvtr/core/mission.hpp"
#include "semvtr/drone/vehicle.hpp"
#include "semvtr/server/frame_detector.hpp"
#include "semvtr/server/hub.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr::server {

namespace detail {
class RouteRecorder;
struct MissionSnapshot;
class VideoEncoder;
}

// A command the pipeline cannot carry out now; `kind` maps to an HTTP status in the API.
struct MissionError : std::runtime_error {
  enum class Kind { bad_request, not_found, conflict, unavailable };
  MissionError(Kind kind, const std::string& message) : std::runtime_error(message), kind(kind) {}
  Kind kind;
};

enum class Pilot { none, manual, autopilot };
std::string_view to_string(Pilot pilot);

// What only a simulator can do: fly the world's teach path by itself, and put the drone back.
class SimulatorControl {
 public:
  virtual ~SimulatorControl() = default;
  virtual void start_teach_autopilot() = 0;  // fly the teach path from where the drone is
  virtual bool teach_autopilot_active() const = 0;  // false once the end of the path is reached
  virtual void stop_teach_autopilot() = 0;
  virtual void reset_to_start() = 0;  // landed at the start of the teach path
};


struct PipelineConfig {
  Config mission = Config::named("default");  // for teaching, and repeats without a profile
  // Stream rates, Hz. Vision = detections, match and heatmap, at most once per observation.
  double state_hz = 5, telemetry_hz = 15, pose_hz = 15, control_hz = 15, vision_hz = 10;
  double video_fps = 10;
  int jpeg_quality = 70;           // MJPEG, 1..100
  int thumbnail_width_px = 320;    // keyframe thumbnails, scaled keeping the aspect ratio
  int thumbnail_quality = 75;
  int heatmap_max_rows = 120;
  std::chrono::milliseconds deadman{500};      // no stick for this long: hover
  std::chrono::milliseconds frame_timeout{200};  // next_frame wait, also the idle tick
  std::chrono::seconds takeoff_timeout{20};    // teach/repeat waiting for the drone to be up
  // The route writer thread's queue: keyframes waiting for the disk (one more aborts the teach),
  // and frames waiting for their thumbnail (beyond this a keyframe is stored without one).
  std::size_t writer_queue_keyframes = 256;
  std::size_t writer_queue_image_bytes = std::size_t(64) << 20;
  std::chrono::milliseconds route_close_timeout{5000};  // teach/stop waits this long for the manifest
  std::string world_name;          // stored in route metadata when known
};

// Periods between consecutive frames processed, for tests and benchmarks.
struct TickStats {
  std::uint64_t ticks = 0;
  std::vector<double> periods_ms;  // the most recent periods, oldest first
  std::vector<double> busy_ms;     // the processing time of the same ticks
};

class Pipeline {
 public:
  Pipeline(std::shared_ptr<Vehicle> vehicle, RouteStore& store, Hub& hub, PipelineConfig config,
           std::unique_ptr<SimulatorControl> simulator = nullptr, FrameDetector detector = {});
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  void start();  // starts the thread
  void stop();   // stops the thread (no flight action); idempotent
  // Stops any mission, hovers, lands and waits until landed (or `timeout`).
  void shutdown_flight(std::chrono::milliseconds timeout);

  // Commands. Throw MissionError when not possible now.
  // teach creates the route folder outside the lock (the tick never waits on that disk work);
  // meanwhile other missions are refused, and a stop, land or emergency cancels the teach, which
  // then removes its new route and throws.
  RouteManifest teach(const std::string& name, Pilot pilot);
  RouteManifest stop_teach();
  void repeat(const std::string& route_id, const std::optional<std::string>& profile,
              const nlohmann::json& config_patch);
  void stop_mission(const std::string& reason);
  void takeoff();
  void land();
  void emergency();
  void stick(const VelocityCommand& command);
  void reset_simulator();

  // The body of GET /api/status.
  nlohmann::json status() const;
  bool has_simulator() const { return simulator_ != nullptr; }
  bool route_in_use(const std::string& route_id) const;
  CameraSize camera() const { return camera_; }
  std::string describe() const { return description_; }
  const PipelineConfig& config() const { return config_; }
  TickStats tick_stats() const;

 private:
  struct Pending;
  struct Rates;
  struct Closing;
  enum class Source { mission, manual, autopilot, hover };  // who decided the last command
  static std::string_view source_name(Source source);
  void run();
  void tick(std::optional<Frame> frame);
  void process_locked(const Frame& frame, const std::vector<Detection>* detections);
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
  void finish_writes();
  std::int64_t kept_keyframes_locked() const;
  void send_command_locked(const VelocityCommand& command, Source source);
  void stop_mission_locked(const std::string& reason);
  void stop_mission_safely_locked(const std::string& reason) noexcept;
  void on_tick_fault(const std::string& what) noexcept;
  void log_fault(const std::string& message) noexcept;
  void ensure_taking_orders_locked() const;
  void ensure_state_known_locked() const;
  void ensure_idle_locked() const;
  void ensure_no_mission_locked() const;
  void ensure_can_teach_locked(Pilot pilot) const;
  void discard_new_route(std::unique_ptr<RouteWriter> writer, const std::string& route_id) noexcept;
  void publish_locked(const Frame& frame, const std::vector<Detection>* detections,
                      const std::optional<Mission::Step>& step);
  void log(const std::string& level, const std::string& message);
  // One stream message to the hub, serialised once with invalid UTF-8 replaced.
  void publish(Channel channel, const char* type, const nlohmann::json& body);
  bool manual_allowed_locked() const;
  nlohmann::json status_locked() const;
  detail::MissionSnapshot snapshot_locked() const;
  std::optional<DetectorStats> detector_stats() const;  // none unless the detector has been given frames
  void record_tick(std::chrono::steady_clock::time_point start);

  std::shared_ptr<Vehicle> vehicle_;
  RouteStore& store_;
  Hub& hub_;
  PipelineConfig config_;
  std::unique_ptr<SimulatorControl> simulator_;
  FrameDetector detector_;
  std::atomic<bool> detector_used_{false};
  CameraSize camera_;
  std::string description_;

  mutable std::mutex mutex_;  // everything below
  Mission mission_;
  Pilot pilot_ = Pilot::none;
  std::unique_ptr<Pending> pending_;
  // A teach whose route folder teach() is creating outside the lock: other missions wait for it.
  struct StartingTeach {
    std::string route_id;                  // empty until the id is chosen
    std::optional<std::string> cancelled;  // a stop meanwhile: why (the teach then does not start)
  };
  std::optional<StartingTeach> starting_teach_;
  std::shared_ptr<detail::RouteRecorder> recorder_;  // the route being taught (or about to be)
  std::vector<Closing> closing_;  // routes whose writer thread is still writing the manifest
  bool shutting_down_ = false;    // no new orders: only stop, land and emergency
  struct FaultReport {            // the last control loop fault told to the operator
    std::string what;
    std::chrono::steady_clock::time_point at{};
    int repeats = 0;
  } fault_report_;
  std::optional<RouteManifest> route_;  // being taught or repeated, or the last one
  std::optional<std::chrono::steady_clock::time_point> mission_start_;
  std::optional<double> teach_start_s_;
  std::optional<Pose> last_pose_;
  double teach_length_m_ = 0;
  VelocityCommand stick_, last_command_;
  Source last_source_ = Source::hover;
  bool hold_commands_ = false;  // after land/emergency: send nothing until the next take-off
  std::chrono::steady_clock::time_point stick_time_{};
  Telemetry telemetry_;
  std::optional<Mission::Step> last_step_;
  std::optional<MatchResult> last_match_;  // of the last observation, for the status
  std::optional<Pose> pose_;               // of the last frame, when known
  std::unique_ptr<Rates> rates_;
  MissionState published_state_ = MissionState::idle;
  std::string published_reason_;

  mutable std::mutex stats_mutex_;
  TickStats stats_;
  std::optional<std::chrono::steady_clock::time_point> last_tick_;

  std::unique_ptr<detail::VideoEncoder> video_;

  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace semvtr::server
