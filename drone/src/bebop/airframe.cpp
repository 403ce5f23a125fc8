#include "semvtr/drone/bebop/airframe.hpp"

#include <algorithm>
#include <cmath>

#include "semvtr/core/angles.hpp"

namespace semvtr::bebop {
namespace {

std::int8_t percent(double share) {
  return static_cast<std::int8_t>(std::lround(std::clamp(share, -1.0, 1.0) * 100.0));
}

// The share of the way to `target` covered in dt_s by a first-order lag of time constant tau_s.
double lag(double value, double target, double tau_s, double dt_s) {
  const double gain = tau_s > 0 ? 1 - std::exp(-dt_s / tau_s) : 1;
  return value + gain * (target - value);
}

}  // namespace

double terminal_speed_mps(double tilt_deg, const AirframeConfig& airframe) {
  return kGravity_mps2 * std::tan(tilt_deg * kRadiansPerDegree) / airframe.drag_per_s;
}

double tilt_for_speed_deg(double speed_mps, const AirframeConfig& airframe) {
  return std::atan(speed_mps * airframe.drag_per_s / kGravity_mps2) / kRadiansPerDegree;
}

Pcmd to_pcmd(const VelocityCommand& c, const PcmdScale& s) {
  const auto tilt_share = [&](double fraction) {
    return tilt_for_speed_deg(fraction * s.max_speed_mps, s.airframe) / s.limits.max_tilt_deg;
  };
  Pcmd p;
  p.roll = percent(tilt_share(-c.lateral));
  p.pitch = percent(tilt_share(c.forward));
  p.yaw = percent(-c.yaw_rate);
  p.gaz = percent(c.vertical * s.max_speed_mps / s.limits.max_vertical_speed_mps);
  p.flag = (p.roll != 0 || p.pitch != 0) ? 1 : 0;
  return p;
}

VelocityCommand to_velocity(const Pcmd& p, const PcmdScale& s) {
  const auto speed_share = [&](std::int8_t pct) {
    return terminal_speed_mps(pct / 100.0 * s.limits.max_tilt_deg, s.airframe) / s.max_speed_mps;
  };
  VelocityCommand c;
  if (p.flag) {
    c.forward = speed_share(p.pitch);
    c.lateral = -speed_share(p.roll);
  }
  c.yaw_rate = -p.yaw / 100.0;
  c.vertical = p.gaz / 100.0 * s.limits.max_vertical_speed_mps / s.max_speed_mps;
  return c;
}

void Airframe::step(const Pcmd& p, const PilotingLimits& limits, double dt_s) {
  if (!(dt_s > 0)) return;
  AirframeVelocity& v = velocity_;
  if (p.flag) {
    // dv/dt = g tan(tilt) - drag v: exactly a lag of 1 / drag towards the terminal speed.
    const double tau = 1 / config_.drag_per_s;
    v.forward_mps = lag(v.forward_mps, terminal_speed_mps(p.pitch / 100.0 * limits.max_tilt_deg, config_), tau, dt_s);
    v.left_mps = lag(v.left_mps, -terminal_speed_mps(p.roll / 100.0 * limits.max_tilt_deg, config_), tau, dt_s);
  } else {
    v.forward_mps = lag(v.forward_mps, 0, config_.hold_response_s, dt_s);
    v.left_mps = lag(v.left_mps, 0, config_.hold_response_s, dt_s);
  }
  v.up_mps = lag(v.up_mps, p.gaz / 100.0 * limits.max_vertical_speed_mps, config_.vertical_response_s, dt_s);
  v.yaw_rate_rps = lag(v.yaw_rate_rps, -p.yaw / 100.0 * limits.max_rotation_speed_dps * kRadiansPerDegree,
                       config_.yaw_response_s, dt_s);
}

}  // namespace semvtr::bebop
