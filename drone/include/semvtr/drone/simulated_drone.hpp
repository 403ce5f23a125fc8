#pragma once
// The simulator behind the Vehicle interface, running in real time for the server: a thread of
// its own (started by start(), not the constructor) steps a Simulator once per frame period and
// queues frames with their detections, telemetry, ground-truth pose and, optionally, the rendered
// picture. Every member is thread-safe.
//
// Safety as on the real drone: the latest command wins and is held for command_timeout, then the
// vehicle hovers; emergency() takes effect at once.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "semvtr/drone/simulator.hpp"
#include "semvtr/drone/simulator_control.hpp"
#include "semvtr/drone/teach_path.hpp"
#include "semvtr/drone/vehicle.hpp"
#include "semvtr/drone/world.hpp"

namespace semvtr {

struct SimulatedDroneOptions {
  std::uint64_t seed = 1;     // of the simulator's random generator
  double rate_hz = 0;         // frames per second; 0 takes the world's detector.rate_hz
  double time_scale = 1.0;    // simulated seconds per wall-clock second (2: twice as fast)
  bool render_images = true;  // attach the rendered camera picture to every frame
  // Attach the world's detector model's detections; false sends the picture alone, as a real
  // camera does, for a real detector to read (`serve --drone sim --model`).
  bool model_detections = true;
  std::chrono::milliseconds command_timeout{500};  // a command older than this means hover
  std::size_t max_queued_frames = 2;               // frames waiting for next_frame; the oldest is dropped
  std::optional<Pose> start;                       // landed at the teach start when empty
};

class SimulatedDrone : public Vehicle, public SimulatorControl {
 public:
  explicit SimulatedDrone(World world, SimulatedDroneOptions options = {});
  ~SimulatedDrone() override;  // stop()s
  SimulatedDrone(const SimulatedDrone&) = delete;
  SimulatedDrone& operator=(const SimulatedDrone&) = delete;

  void start();  // launches the simulation thread; does nothing when it runs
  void stop();   // joins it; next_frame() then returns empty at once until start()
  bool running() const;

  void takeoff() override;
  void land() override;                                   // also ends the autopilot
  void emergency() override;                              // also ends the autopilot
  void command(const VelocityCommand& command) override;  // ignored while the autopilot flies
  std::optional<Frame> next_frame(std::chrono::milliseconds timeout) override;
  Telemetry telemetry() const override;
  CameraSize camera() const override;
  std::string describe() const override;  // "simulator (sfu-arena)"
  SimulatorControl* simulator() override { return this; }

  // Starts a new trial at `start` (see Simulator::reset); ends the autopilot, drops queued frames.
  void reset(const Pose& start, FlyingState state = FlyingState::hovering);
  // reset() to a repeat start drawn from the simulator's generator (sample_repeat_start),
  // hovering; returns it.
  Pose reset_to_repeat_start();
  // The simulated pilot teaches: the vehicle is put at the teach start, hovering at the teach
  // altitude, and flies the world's teach path (TeachAutopilot) until the end, then hovers.
  void start_autopilot() override;
  void stop_autopilot() override;  // hover where it is
  bool autopilot_active() const override;
  void reset_to_start() override;  // reset(teach_start_pose(world().teach), hovering)
  // Metres flown along the teach path, when the autopilot has run since the last reset.
  std::optional<double> autopilot_progress_m() const;

  Pose ground_truth() const;  // T_world_body now
  std::optional<std::string> failure() const;
  double time_s() const;  // simulated clock
  const World& world() const override { return world_; }

 private:
  void run();
  void tick(std::chrono::steady_clock::time_point now);  // these two with the lock held
  void reset_locked(const Pose& start, FlyingState state);

  const World world_;  // immutable copy, readable without the lock
  const SimulatedDroneOptions options_;
  const double rate_hz_;

  mutable std::mutex mutex_;
  std::condition_variable frame_ready_, wake_;
  Simulator sim_;
  std::optional<TeachAutopilot> autopilot_;
  bool autopilot_flying_ = false;
  VelocityCommand command_;
  std::chrono::steady_clock::time_point command_at_{};
  std::deque<Frame> frames_;
  std::deque<Frame> in_flight_;  // taken, not yet delivered (world camera.latency_ms)
  bool running_ = false, stopping_ = false, closed_ = false;
  std::thread thread_;
};

}  // namespace semvtr
