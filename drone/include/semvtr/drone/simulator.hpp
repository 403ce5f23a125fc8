#pragma once
// A simulated Bebop 2 in a world (world.hpp): flight dynamics, collisions, the simulated object
// detector of world-format.md and a rendered camera view. Deterministic: every random draw comes
// from one std::mt19937_64 seeded at construction, so a seed replays a trial exactly. Simulated
// time advances only in step(); it has nothing to do with wall time.
//
// Frames:
// - world: x east, y north, z up, metres (world-format.md).
// - body (T_world_body, a Pose): origin at the vehicle's centre, x forward, y left, z up; `yaw` is
//   the heading, radians counter-clockwise from world +x.
// - camera: on the body origin, turned about the body's y axis by camera.pitch_deg (negative looks
//   down), no roll. Optical frame x right, y down, z along the optical axis. Pixels:
//   u = width/2 + f x/z, v = height/2 + f y/z, f = (width/2) / tan(hfov/2); so u grows to the
//   body's right and v downwards, origin top-left.
//
// Dynamics (while hovering or flying): commands are fractions -1..1 of max_speed_mps (forward,
// lateral left-positive, vertical up-positive) and max_yaw_rate_dps (counter-clockwise); the body
// velocities follow them with a first-order lag of response_time_s. On top, a horizontal drift
// velocity (an Ornstein-Uhlenbeck random walk with stationary standard deviation drift_sigma_mps
// and correlation time kDriftCorrelation_s) models air currents and imperfect position hold.
// Takeoff climbs to kTakeoffAltitude_m at kClimbRate_mps (takingoff, then hovering); landing
// descends at the same rate. The vehicle is "flying" while commanded or moving, else "hovering".
// Telemetry is the vehicle's own estimate, with per-flight errors: the heading a bias (sigma 2
// degrees, like an AHRS), the horizontal speed a scale (sigma 5 %, like optical flow).

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "semvtr/core/types.hpp"
#include "semvtr/drone/vehicle.hpp"
#include "semvtr/drone/world.hpp"

namespace semvtr {
namespace detail {
struct NoiseBank;  // picture_render.hpp
}

// What the camera sees of one object, before detector noise.
struct ObjectView {
  double visible_fraction = 0;  // share of the 3x3x3 grid points in front, in the image, unhidden
  Box box;                      // bounding box of the visible points' projections (pixels)
};

class Simulator {
 public:
  static constexpr double kTakeoffAltitude_m = 1.0;
  static constexpr double kClimbRate_mps = 0.5;       // takeoff and landing
  static constexpr double kDriftCorrelation_s = 2.0;  // of the drift random walk
  static constexpr double kHalfHeight_m = 0.05;       // vertical half extent, for collisions
  static constexpr double kMaxSubstep_s = 0.01;       // step() integrates in substeps this short

  // Starts landed at the first teach waypoint facing along the first segment, at time 0.
  Simulator(World world, std::uint64_t seed);

  // Begins a trial at `start`: zero velocity and drift, no failure. landed or emergency put the
  // vehicle on the floor (z = 0). The clock and the random generator keep running.
  void reset(const Pose& start, FlyingState state = FlyingState::hovering);
  // Moves the vehicle without dynamics (kinematic drivers, tests); keeps the flying state and
  // reports a collision there like step().
  void set_pose(const Pose& T_world_body);

  void takeoff();    // on the floor (landed, or after emergency()) -> takingoff; not after a failure
  void land();       // airborne -> landing -> landed
  void emergency();  // airborne: motors cut, drops to the floor, state emergency
  // Advances simulated time by dt_s under `command` (ignored unless hovering or flying). Stops
  // moving once failure() is set.
  void step(const VelocityCommand& command, double dt_s);

  // Why the trial ended, once it has: "collision with wall divider", "collision with chair
  // chair-n", "left the arena", "hit the ceiling". The vehicle then lies on the floor where it
  // failed (state emergency) until reset().
  const std::optional<std::string>& failure() const { return failure_; }

  Pose pose() const { return pose_; }  // T_world_body, ground truth
  double time_s() const { return time_s_; }
  FlyingState flying_state() const { return state_; }
  Telemetry telemetry() const;
  const World& world() const { return world_; }
  // The trial's generator, for the other draws of a trial (sample_repeat_start), so that one
  // seed covers them all.
  std::mt19937_64& random() { return rng_; }
  CameraSize camera() const { return {world_.camera.width_px, world_.camera.height_px}; }

  // One detector frame at the current pose (world-format.md, "Detector model"); draws from the
  // generator, so calling it changes what follows.
  std::vector<Detection> detect();
  // The noise-free view of an object from the current pose.
  ObjectView view_of(const WorldObject& object) const;
  // The camera's picture (BGR, camera size): floor, room, walls, objects as shaded boxes with
  // their class names. In a world with pictures (World::has_pictures) objects with an appearance
  // are their pictures, the others boxes without names, and render.lighting applies; its sensor
  // noise is deterministic per seed and time_s(). Reads no draws of the trial's generator.
  cv::Mat render() const;
  // timestamp, telemetry, detect() and the ground-truth pose; the picture when with_image.
  Frame frame(bool with_image = false);

 private:
  void substep(const VelocityCommand& command, double h);
  void fly(const VelocityCommand& command, double h);
  void check_failure();
  void fail(std::string why);
  Detection false_positive();

  World world_;
  std::mt19937_64 rng_;
  std::uint64_t seed_;                              // for the render's own noise
  std::shared_ptr<const detail::NoiseBank> noise_;  // sensor noise drawn once; null without noise
  double heading_bias_rad_ = 0;                     // this flight's AHRS heading error (telemetry yaw - true yaw)
  double speed_scale_ = 1;                          // this flight's reported horizontal speed / true speed
  std::vector<int> world_classes_;                  // distinct object class ids, ascending (false positives)
  Pose pose_;
  FlyingState state_ = FlyingState::landed;
  double time_s_ = 0;
  double airborne_s_ = 0;                                                  // for the battery
  double forward_mps_ = 0, left_mps_ = 0, up_mps_ = 0, yaw_rate_rps_ = 0;  // body velocities
  double drift_x_mps_ = 0, drift_y_mps_ = 0;                               // world frame
  std::optional<std::string> failure_;
};

}  // namespace semvtr
