#pragma once
// How a Bebop 2 turns PCMD into motion (fact sheet §11, §15), for the fake drone and for the
// driver's mapping of a VelocityCommand: roll / pitch are percent of MaxTilt and tilt the
// airframe, which accelerates at g tan(tilt) against a linear drag to a terminal speed
// g tan(tilt) / drag; yaw is percent of MaxRotationSpeed and gaz percent of MaxVerticalSpeed,
// each reached after a short lag. With flag 0 the drone holds its position: it brakes to a stop.

#include "semvtr/core/types.hpp"
#include "semvtr/drone/bebop/messages.hpp"

namespace semvtr::bebop {

inline constexpr double kGravity_mps2 = 9.81;

// The drone's piloting settings, as sent on connect (BebopConfig) and reported back.
struct PilotingLimits {
  double max_tilt_deg = 10;            // PilotingSettings.MaxTilt
  double max_vertical_speed_mps = 1;   // SpeedSettings.MaxVerticalSpeed
  double max_rotation_speed_dps = 90;  // SpeedSettings.MaxRotationSpeed
};

struct AirframeConfig {
  // Linear drag, 1/s: the terminal speed at tilt a is g tan(a) / drag, reached with time constant
  // 1 / drag. 0.35 puts the commonly quoted 16 m/s top speed at the 30 degree top tilt (fact sheet
  // §15: neither confirmed); check it on the first flight (docs/bebop.md).
  double drag_per_s = 0.35;
  double hold_response_s = 0.25;  // flag 0: the drone's own position hold brakes with this lag
  double vertical_response_s = 0.25, yaw_response_s = 0.25;  // lags of gaz and yaw
};

// Horizontal speed a constant tilt reaches, m/s.
double terminal_speed_mps(double tilt_deg, const AirframeConfig& airframe = {});
// The tilt whose terminal speed is `speed_mps`, degrees (signed as the speed).
double tilt_for_speed_deg(double speed_mps, const AirframeConfig& airframe = {});

// What a command of 1.0 means to the driver: forward / lateral ask for max_speed_mps (reached as
// the terminal speed of the tilt computed through `airframe`), vertical for max_speed_mps of climb,
// yaw_rate for all of MaxRotationSpeed; the same meaning as the simulator's vehicle of max speed
// 1 m/s, so that the figures tuned there hold.
struct PcmdScale {
  double max_speed_mps = 1;
  PilotingLimits limits;
  AirframeConfig airframe;
};
// semvtr's command (left and counter-clockwise positive) as a PCMD; all zero (flag 0) hovers.
// Percentages are clamped to -100..100 (the speed is then the tilt limit's).
Pcmd to_pcmd(const VelocityCommand& command, const PcmdScale& scale = {});
// The inverse, up to the rounding to whole percent.
VelocityCommand to_velocity(const Pcmd& pcmd, const PcmdScale& scale = {});

// Body velocities of the airframe under PCMD: x forward, y left, z up (m/s), yaw rate
// counter-clockwise (rad/s).
struct AirframeVelocity {
  double forward_mps = 0, left_mps = 0, up_mps = 0, yaw_rate_rps = 0;
};

class Airframe {
 public:
  explicit Airframe(AirframeConfig config = {}) : config_(config) {}
  // Advances dt_s under `pcmd` (exact for a constant command over dt_s).
  void step(const Pcmd& pcmd, const PilotingLimits& limits, double dt_s);
  void stop() { velocity_ = {}; }                                  // on the ground, landing, after a crash
  void set_velocity(const AirframeVelocity& v) { velocity_ = v; }  // a prediction taking a report
  const AirframeVelocity& velocity() const { return velocity_; }

 private:
  AirframeConfig config_;
  AirframeVelocity velocity_;
};

}  // namespace semvtr::bebop
