#include "semvtr/drone/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "detail/geometry.hpp"
#include "detail/picture_render.hpp"
#include "detail/random.hpp"
#include "semvtr/core/angles.hpp"
#include "semvtr/drone/teach_path.hpp"

namespace semvtr {
namespace {

constexpr double kBatteryLife_s = 20 * 60;  // a Bebop 2 flies about 20 minutes
constexpr double kMovingCommand = 0.01;     // |command| above this counts as flying
constexpr double kMovingSpeed_mps = 0.05;

double wrap_angle(double a) {
  a = std::fmod(a + std::numbers::pi, 2 * std::numbers::pi);
  if (a < 0) a += 2 * std::numbers::pi;
  return a - std::numbers::pi;
}

bool airborne(FlyingState s) {
  return s == FlyingState::takingoff || s == FlyingState::hovering || s == FlyingState::flying ||
         s == FlyingState::landing;
}

constexpr double kHeadingBiasSigma_rad = deg_to_rad(2.0);
constexpr double kSpeedScaleSigma = 0.05;  // optical flow reads speed through the altitude it measures

// Fraction of the way a first-order lag of time constant tau moves towards its target in h.
double lag_gain(double h, double tau) { return tau > 0 ? 1 - std::exp(-h / tau) : 1.0; }

// The AHRS heading's error for one flight: a compass-referenced yaw differs between two flights
// in the same room by a few degrees. Its own generator, so the flight's other draws stay the same.
double heading_bias(std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x6a09e667f3bcc908ULL);
  return kHeadingBiasSigma_rad * detail::normal(rng);
}

// The factor between the speed the vehicle reports and its true speed, for one flight: its own
// generator too, so adding it changed no other draw.
double speed_scale(std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0xbb67ae8584caa73bULL);
  return 1.0 + kSpeedScaleSigma * detail::normal(rng);
}

}  // namespace

Simulator::Simulator(World world, std::uint64_t seed)
    : world_(std::move(world)),
      rng_(seed),
      seed_(seed),
      heading_bias_rad_(heading_bias(seed)),
      speed_scale_(speed_scale(seed)) {
  if (world_.render.lighting && world_.render.lighting->noise_sigma > 0)
    noise_ = std::make_shared<const detail::NoiseBank>(cv::Size(world_.camera.width_px, world_.camera.height_px),
                                                       world_.render.lighting->noise_sigma, seed);
  std::set<int> classes;
  for (const auto& o : world_.objects) classes.insert(o.class_id);
  world_classes_.assign(classes.begin(), classes.end());
  reset(teach_start_pose(world_.teach), FlyingState::landed);
}

void Simulator::reset(const Pose& start, FlyingState state) {
  pose_ = start;
  pose_.yaw = wrap_angle(start.yaw);
  if (!airborne(state)) pose_.z = 0;
  state_ = state;
  forward_mps_ = left_mps_ = up_mps_ = yaw_rate_rps_ = 0;
  drift_x_mps_ = drift_y_mps_ = 0;
  failure_.reset();
}

void Simulator::set_pose(const Pose& T_world_body) {
  pose_ = T_world_body;
  pose_.yaw = wrap_angle(T_world_body.yaw);
  check_failure();
}

void Simulator::takeoff() {
  if (failure_) return;
  if (state_ == FlyingState::landed || state_ == FlyingState::emergency) state_ = FlyingState::takingoff;
}

void Simulator::land() {
  if (state_ == FlyingState::takingoff || state_ == FlyingState::hovering || state_ == FlyingState::flying)
    state_ = FlyingState::landing;
}

void Simulator::emergency() {
  if (!airborne(state_)) return;
  state_ = FlyingState::emergency;
  pose_.z = 0;
  forward_mps_ = left_mps_ = up_mps_ = yaw_rate_rps_ = 0;
}

void Simulator::step(const VelocityCommand& command, double dt_s) {
  if (!(dt_s > 0)) return;
  const int n = static_cast<int>(std::ceil(dt_s / kMaxSubstep_s));
  const double h = dt_s / n;
  for (int i = 0; i < n; ++i) {
    if (!failure_) substep(command, h);
  }
  time_s_ += dt_s;
}

void Simulator::substep(const VelocityCommand& command, double h) {
  if (airborne(state_)) airborne_s_ += h;
  switch (state_) {
    case FlyingState::landed:
    case FlyingState::emergency:
    case FlyingState::unknown:  // never the simulator's own state
      return;
    case FlyingState::takingoff:
      up_mps_ = kClimbRate_mps;
      pose_.z = std::min(kTakeoffAltitude_m, pose_.z + kClimbRate_mps * h);
      if (pose_.z >= kTakeoffAltitude_m) {
        up_mps_ = 0;
        state_ = FlyingState::hovering;
      }
      break;
    case FlyingState::landing:
      forward_mps_ = left_mps_ = yaw_rate_rps_ = 0;
      up_mps_ = -kClimbRate_mps;
      pose_.z = std::max(0.0, pose_.z - kClimbRate_mps * h);
      if (pose_.z <= 0) {
        up_mps_ = 0;
        state_ = FlyingState::landed;
      }
      break;
    case FlyingState::hovering:
    case FlyingState::flying:
      fly(command, h);
      break;
  }
  check_failure();
}

void Simulator::fly(const VelocityCommand& command, double h) {
  const auto& v = world_.vehicle;
  const auto clamp1 = [](double c) { return std::clamp(c, -1.0, 1.0); };
  const double a = lag_gain(h, v.response_time_s);
  forward_mps_ += a * (clamp1(command.forward) * v.max_speed_mps - forward_mps_);
  left_mps_ += a * (clamp1(command.lateral) * v.max_speed_mps - left_mps_);
  up_mps_ += a * (clamp1(command.vertical) * v.max_speed_mps - up_mps_);
  yaw_rate_rps_ += a * (clamp1(command.yaw_rate) * v.max_yaw_rate_dps * kRadiansPerDegree - yaw_rate_rps_);

  if (v.drift_sigma_mps > 0) {
    // Ornstein-Uhlenbeck: exact discretisation, stationary std drift_sigma_mps.
    const double decay = std::exp(-h / kDriftCorrelation_s);
    const double kick = v.drift_sigma_mps * std::sqrt(1 - decay * decay);
    drift_x_mps_ = decay * drift_x_mps_ + kick * detail::normal(rng_);
    drift_y_mps_ = decay * drift_y_mps_ + kick * detail::normal(rng_);
  }

  const double c = std::cos(pose_.yaw), s = std::sin(pose_.yaw);
  pose_.x += (c * forward_mps_ - s * left_mps_ + drift_x_mps_) * h;
  pose_.y += (s * forward_mps_ + c * left_mps_ + drift_y_mps_) * h;
  pose_.z = std::max(0.0, pose_.z + up_mps_ * h);
  pose_.yaw = wrap_angle(pose_.yaw + yaw_rate_rps_ * h);

  const bool commanded = std::abs(command.forward) > kMovingCommand || std::abs(command.lateral) > kMovingCommand ||
                         std::abs(command.vertical) > kMovingCommand || std::abs(command.yaw_rate) > kMovingCommand;
  const bool moving = std::hypot(forward_mps_, left_mps_, up_mps_) > kMovingSpeed_mps;
  state_ = commanded || moving ? FlyingState::flying : FlyingState::hovering;
}

void Simulator::check_failure() {
  if (failure_ || !airborne(state_)) return;
  const Point2 p{pose_.x, pose_.y};
  const auto& arena = world_.arena;
  if (p.x < arena.min.x || p.x > arena.max.x || p.y < arena.min.y || p.y > arena.max.y) return fail("left the arena");
  if (pose_.z + kHalfHeight_m > arena.ceiling_m) return fail("hit the ceiling");
  const double r = world_.vehicle.radius_m;
  const double bottom = pose_.z - kHalfHeight_m, top = pose_.z + kHalfHeight_m;
  for (const auto& w : world_.walls)
    if (bottom < w.height_m && detail::distance_to_segment(p, w.from, w.to) < r)
      return fail("collision with wall " + w.id);
  for (const auto& o : world_.objects)
    if (bottom < o.position.z + o.size.z && top > o.position.z && detail::distance_to_footprint(p, o) < r)
      return fail("collision with " + o.class_name + " " + o.id);
}

void Simulator::fail(std::string why) {
  failure_ = std::move(why);
  state_ = FlyingState::emergency;
  pose_.z = 0;
  forward_mps_ = left_mps_ = up_mps_ = yaw_rate_rps_ = 0;
  drift_x_mps_ = drift_y_mps_ = 0;
}

Telemetry Simulator::telemetry() const {
  Telemetry t;
  const double battery = std::max(0.0, 100.0 * (1 - airborne_s_ / kBatteryLife_s));
  t.battery_percent = battery;
  t.flying_state = state_;
  t.altitude_m = pose_.z;
  t.yaw_rad = std::remainder(pose_.yaw + heading_bias_rad_, 2 * std::numbers::pi);
  const double c = std::cos(pose_.yaw), s = std::sin(pose_.yaw);
  const bool moving = airborne(state_);
  t.speed_x_mps = moving ? speed_scale_ * (c * forward_mps_ - s * left_mps_ + drift_x_mps_) : 0;
  t.speed_y_mps = moving ? speed_scale_ * (s * forward_mps_ + c * left_mps_ + drift_y_mps_) : 0;
  t.speed_z_mps = moving ? up_mps_ : 0;
  if (battery < 20) t.alerts.push_back("low_battery");
  if (failure_) t.alerts.push_back("cut_out");
  return t;
}

Frame Simulator::frame(bool with_image) {
  Frame f;
  f.timestamp_s = time_s_;
  f.telemetry = telemetry();
  f.detections = detect();
  if (with_image) f.image = render();
  f.T_world_body = pose_;
  return f;
}

}  // namespace semvtr
