#pragma once
// The one vehicle interface that the server and the experiment runner drive, the same for the
// simulator and the real Bebop 2.

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "semvtr/core/types.hpp"

namespace semvtr {

class SimulatorControl;  // simulator_control.hpp

// The Bebop's own flying-state names, and unknown until the vehicle has said.
enum class FlyingState { landed, takingoff, hovering, flying, landing, emergency, unknown };
std::string_view to_string(FlyingState state);

// How the link to the vehicle stands. connecting: on the way to its first full state report;
// lost: nothing heard for the link timeout; reconnecting: shaking hands and asking for the
// states again. The simulator is always connected.
enum class LinkState { connecting, connected, lost, reconnecting };
std::string_view to_string(LinkState state);
// Whether the vehicle hears us: connecting or connected, not lost or reconnecting.
inline bool link_ok(LinkState state) { return state == LinkState::connecting || state == LinkState::connected; }

struct Telemetry {
  std::optional<double> battery_percent;  // unknown until the vehicle reports it
  FlyingState flying_state = FlyingState::unknown;
  double altitude_m = 0;
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;           // attitude
  double speed_x_mps = 0, speed_y_mps = 0, speed_z_mps = 0;  // world-frame velocity when known
  LinkState link = LinkState::connected;
  bool link_ok() const { return semvtr::link_ok(link); }
  std::vector<std::string> alerts;  // e.g. "low_battery", "cut_out", "too_much_angle"
};

// One camera frame with what came with it.
struct Frame {
  double timestamp_s = 0;                            // vehicle clock, seconds
  cv::Mat image;                                     // BGR; empty when the source has none
  std::optional<std::vector<Detection>> detections;  // present when the source already has them
  Telemetry telemetry;
  std::optional<Pose> T_world_body;  // ground truth when there is one (simulator)
};

// What the mission may know of the vehicle from its own telemetry: heading, altitude and velocity
// while its link is up (the last ones may be stale), and a tracked pose when the caller has one.
VehicleState own_state(const Telemetry& telemetry, std::optional<Pose> T_world_body = std::nullopt);

class Vehicle {
 public:
  virtual ~Vehicle() = default;

  virtual void takeoff() = 0;
  virtual void land() = 0;
  // Cuts the motors at once. Must get through whatever else is happening.
  virtual void emergency() = 0;
  // The latest command wins; a vehicle hovers when commands stop arriving (see its docs).
  virtual void command(const VelocityCommand& command) = 0;

  // The next frame, waiting at most `timeout`; empty on timeout or when the vehicle closed.
  virtual std::optional<Frame> next_frame(std::chrono::milliseconds timeout) = 0;
  virtual Telemetry telemetry() const = 0;
  virtual CameraSize camera() const = 0;
  // A short human name: "simulator (sfu-arena)", "Bebop 2 at 192.168.42.1".
  virtual std::string describe() const = 0;
  // The simulator's own controls when this vehicle is one, else none (a real drone). Lives as
  // long as the vehicle.
  virtual SimulatorControl* simulator() { return nullptr; }
};

}  // namespace semvtr
