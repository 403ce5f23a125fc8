#pragma once
// The driver's speed loop. Open loop, the tilt that flies a speed is the one whose terminal speed
// it is (to_pcmd), approached with the drag's time constant (1 / 0.35 = 2.9 s); the simulator the
// repeat was tuned in answers in 0.25 s. So the driver asks for the acceleration
//   a = drag × wanted + gain × (wanted - speed) + integral of integral_gain × (wanted - speed)
// per horizontal axis and flies the tilt atan(a / g): with the loop the speed approaches the wanted
// one with about 1 / (drag + gain) whatever the real drag, and the integral removes what a wrong
// drag leaves. The drone reports its speed at only 5 Hz (SpeedChanged, fact sheet §17), so between
// reports the speed is predicted from the tilts sent through the airframe model (airframe.hpp);
// each report resets the prediction.
//
// Safety: hover (no horizontal command) stays the all-zero PCMD, the drone's own position hold;
// with no report for stale_ms (navdata lost while the link stands) the loop falls back to the open
// loop; the caller tells it whenever it sends a PCMD of its own (hover for a stale command or a
// link down, anything on the ground), so no integral outlives a stop.

#include <optional>

#include "semvtr/drone/bebop/airframe.hpp"
#include "semvtr/drone/vehicle.hpp"

namespace semvtr::bebop {

struct SpeedLoopConfig {
  bool enabled = true;           // false: the open loop (to_pcmd) only
  double gain_per_s = 2.5;       // m/s² asked for per m/s of speed error
  double integral_per_s2 = 3.0;  // m/s² per second per m/s of error; 0: no integral
  int stale_ms = 500;            // no speed report this long (2.5 of the drone's): open loop
};

// The horizontal speed in the body's axes (x forward, y left), from the telemetry's world-frame
// speed and yaw.
struct BodySpeed {
  double forward_mps = 0, left_mps = 0;
};
BodySpeed body_speed(const Telemetry& telemetry);

class SpeedLoop {
 public:
  // `model`: the airframe the prediction assumes (the configured drag).
  explicit SpeedLoop(SpeedLoopConfig config = {}, AirframeConfig model = {});

  // A speed report that arrived at t_s (seconds on the caller's steady clock).
  void measured(const BodySpeed& speed, double t_s);
  // The PCMD for `command` at t_s, called at every PCMD tick while the drone flies the command.
  Pcmd pcmd(const VelocityCommand& command, const PcmdScale& scale, double t_s);
  // The caller sent `sent` itself at t_s (hover: a stale command, the link down, on the ground):
  // the prediction flies it and the integral is forgotten.
  void bypassed(const Pcmd& sent, double t_s);

  const AirframeVelocity& predicted() const { return model_.velocity(); }

 private:
  struct Axis {
    double wanted_mps = 0, accel_mps2 = 0;  // as last flown
    double integral_mps2 = 0;
    bool saturated = false;  // the last tilt was at the limit
  };
  // The acceleration asked for to fly `wanted` at the predicted `speed` on one axis.
  double fly(Axis& axis, double wanted_mps, double speed_mps, const PcmdScale& scale) const;
  // A report's error joins the integral unless it would push further into the tilt limit, or is
  // more than 30 % of the wanted speed (anti-windup). Only reports: the prediction's drag may be
  // wrong, they are not.
  void integrate(Axis& axis, double speed_mps, double dt_s) const;
  void advance(double t_s);  // the prediction to t_s under the PCMD last sent
  void reset();              // forgets the integral

  SpeedLoopConfig config_;
  Airframe model_;
  Pcmd sent_;  // what the model flies until the next pcmd()
  PilotingLimits limits_;
  std::optional<double> at_s_, measured_at_s_;
  std::optional<double> engaged_at_s_;  // the loop flies the command since then (else open loop)
  Axis forward_, left_;
};

}  // namespace semvtr::bebop
