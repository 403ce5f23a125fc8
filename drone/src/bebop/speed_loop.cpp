#include "semvtr/drone/bebop/speed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace semvtr::bebop {
namespace {

// The integral corrects the feed-forward's drag: it only learns near the wanted speed.
constexpr double kIntegralBand = 0.3;

double tilt_limit_mps2(const PilotingLimits& limits) {
  return kGravity_mps2 * std::tan(limits.max_tilt_deg * std::numbers::pi / 180);
}

}  // namespace

BodySpeed body_speed(const Telemetry& t) {
  const double c = std::cos(t.yaw_rad), s = std::sin(t.yaw_rad);
  return {c * t.speed_x_mps + s * t.speed_y_mps, -s * t.speed_x_mps + c * t.speed_y_mps};
}

SpeedLoop::SpeedLoop(SpeedLoopConfig config, AirframeConfig model) : config_(config), model_(model) {}

void SpeedLoop::advance(double t_s) {
  if (at_s_ && t_s > *at_s_) model_.step(sent_, limits_, t_s - *at_s_);
  if (!at_s_ || t_s > *at_s_) at_s_ = t_s;
}

void SpeedLoop::integrate(Axis& axis, double speed_mps, double dt_s) const {
  const double error = axis.wanted_mps - speed_mps;
  if (axis.saturated && (axis.accel_mps2 > 0) == (error > 0)) return;
  if (std::abs(error) > kIntegralBand * std::abs(axis.wanted_mps)) return;  // a transient, not a bias
  const double limit = tilt_limit_mps2(limits_);
  axis.integral_mps2 = std::clamp(axis.integral_mps2 + config_.integral_per_s2 * error * dt_s, -limit, limit);
}

void SpeedLoop::measured(const BodySpeed& speed, double t_s) {
  advance(t_s);
  if (engaged_at_s_) {
    const double dt = t_s - std::max(*engaged_at_s_, measured_at_s_.value_or(*engaged_at_s_));
    integrate(forward_, speed.forward_mps, dt);
    integrate(left_, speed.left_mps, dt);
  }
  AirframeVelocity v = model_.velocity();
  v.forward_mps = speed.forward_mps;
  v.left_mps = speed.left_mps;
  model_.set_velocity(v);
  measured_at_s_ = t_s;
}

void SpeedLoop::reset() {
  forward_ = left_ = Axis{};
  engaged_at_s_.reset();
}

void SpeedLoop::bypassed(const Pcmd& sent, double t_s) {
  advance(t_s);
  sent_ = sent;
  reset();
}

double SpeedLoop::fly(Axis& axis, double wanted_mps, double speed_mps, const PcmdScale& scale) const {
  const double a =
      scale.airframe.drag_per_s * wanted_mps + config_.gain_per_s * (wanted_mps - speed_mps) + axis.integral_mps2;
  axis.wanted_mps = wanted_mps;
  axis.accel_mps2 = a;
  axis.saturated = std::abs(a) >= tilt_limit_mps2(scale.limits);
  return a;
}

Pcmd SpeedLoop::pcmd(const VelocityCommand& command, const PcmdScale& scale, double t_s) {
  advance(t_s);
  limits_ = scale.limits;
  const bool fresh = measured_at_s_ && t_s - *measured_at_s_ <= config_.stale_ms / 1000.0;
  const bool horizontal = command.forward != 0 || command.lateral != 0;
  VelocityCommand flown = command;
  if (config_.enabled && fresh && horizontal) {
    if (!engaged_at_s_) engaged_at_s_ = t_s;
    // to_pcmd flies a command f as the acceleration drag × f × max_speed: the loop's, scaled back.
    const double per_command = scale.airframe.drag_per_s * scale.max_speed_mps;
    const AirframeVelocity& v = model_.velocity();
    flown.forward = fly(forward_, command.forward * scale.max_speed_mps, v.forward_mps, scale) / per_command;
    flown.lateral = fly(left_, command.lateral * scale.max_speed_mps, v.left_mps, scale) / per_command;
    sent_ = to_pcmd(flown, scale);
    sent_.flag = 1;  // a level attitude the loop asks for coasts; flag 0 would brake to a stop
    return sent_;
  }
  reset();
  sent_ = to_pcmd(flown, scale);
  return sent_;
}

}  // namespace semvtr::bebop
