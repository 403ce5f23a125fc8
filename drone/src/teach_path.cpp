#include "semvtr/drone/teach_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "semvtr/core/angles.hpp"

namespace semvtr {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTiny = 1e-9;

double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

struct Dir {
  double x, y;
};
Dir unit(const Point2& a, const Point2& b) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  return {(b.x - a.x) / len, (b.y - a.y) / len};
}

}  // namespace

Point2 TeachPath::Piece::at(double t) const {
  if (std::abs(curvature) < kTiny) return {start.x + t * std::cos(heading), start.y + t * std::sin(heading)};
  const double h = heading + curvature * t;
  return {start.x + (std::sin(h) - std::sin(heading)) / curvature,
          start.y - (std::cos(h) - std::cos(heading)) / curvature};
}

TeachPath::TeachPath(const TeachSpec& teach) : altitude_m_(teach.altitude_m) {
  std::vector<Point2> w;  // waypoints without repeats
  for (const auto& p : teach.path)
    if (w.empty() || std::hypot(p.x - w.back().x, p.y - w.back().y) > kTiny) w.push_back(p);
  if (w.size() < 2) throw std::invalid_argument("teach.path: needs two distinct waypoints");

  // Per waypoint: signed turn and the tangent length its arc takes from each adjacent segment.
  const std::size_t n = w.size();
  std::vector<double> turn(n, 0), tangent(n, 0), radius(n, 0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Dir a = unit(w[i - 1], w[i]), b = unit(w[i], w[i + 1]);
    turn[i] = std::atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y);
    const double half_tan = std::tan(0.5 * std::abs(turn[i]));
    const double room = 0.5 * std::min(std::hypot(w[i].x - w[i - 1].x, w[i].y - w[i - 1].y),
                                       std::hypot(w[i + 1].x - w[i].x, w[i + 1].y - w[i].y));
    tangent[i] = std::min(teach.corner_radius_m * half_tan, room);
    radius[i] = half_tan > kTiny ? tangent[i] / half_tan : 0;
    if (radius[i] < 1e-6) tangent[i] = radius[i] = 0;  // a sharp corner: the heading jumps
  }

  double s = 0;
  const auto add = [&](Point2 start, double heading, double length, double curvature) {
    if (length <= kTiny) return;
    pieces_.push_back({start, heading, length, curvature, s});
    s += length;
  };
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Dir d = unit(w[i], w[i + 1]);
    const double heading = std::atan2(d.y, d.x);
    const double len = std::hypot(w[i + 1].x - w[i].x, w[i + 1].y - w[i].y);
    add({w[i].x + tangent[i] * d.x, w[i].y + tangent[i] * d.y}, heading, len - tangent[i] - tangent[i + 1], 0);
    if (radius[i + 1] > 0)
      add({w[i + 1].x - tangent[i + 1] * d.x, w[i + 1].y - tangent[i + 1] * d.y}, heading,
          radius[i + 1] * std::abs(turn[i + 1]), (turn[i + 1] > 0 ? 1 : -1) / radius[i + 1]);
  }
  length_m_ = s;
}

const TeachPath::Piece& TeachPath::piece_at(double s) const {
  const auto it =
      std::upper_bound(pieces_.begin(), pieces_.end(), s, [](double v, const Piece& p) { return v < p.s0; });
  return it == pieces_.begin() ? pieces_.front() : *(it - 1);
}

Pose TeachPath::pose_at(double s) const {
  s = std::clamp(s, 0.0, length_m_);
  const Piece& p = piece_at(s);
  const double t = std::min(s - p.s0, p.length);
  const Point2 at = p.at(t);
  return {at.x, at.y, altitude_m_, wrap_angle(p.heading + p.curvature * t)};
}

double TeachPath::curvature_at(double s) const { return piece_at(std::clamp(s, 0.0, length_m_)).curvature; }

TeachPath::Projection TeachPath::project(const Point2& q, double s_min, double s_max) const {
  s_min = std::clamp(s_min, 0.0, length_m_);
  s_max = std::clamp(s_max, s_min, length_m_);
  double best_s = s_min, best_d = std::numeric_limits<double>::infinity();
  for (const auto& p : pieces_) {
    const double lo = std::max(0.0, s_min - p.s0), hi = std::min(p.length, s_max - p.s0);
    if (lo > hi) continue;
    double t;
    if (std::abs(p.curvature) < kTiny) {
      t = (q.x - p.start.x) * std::cos(p.heading) + (q.y - p.start.y) * std::sin(p.heading);
    } else {
      const double r = 1 / p.curvature;  // signed: the centre is r to the left of the start
      const Point2 c{p.start.x - r * std::sin(p.heading), p.start.y + r * std::cos(p.heading)};
      const double a0 = std::atan2(p.start.y - c.y, p.start.x - c.x), a = std::atan2(q.y - c.y, q.x - c.x);
      const double swept = std::fmod((a - a0) * (p.curvature > 0 ? 1 : -1) + 4 * kPi, 2 * kPi);
      const double arc = p.length / std::abs(r);
      if (swept <= arc)
        t = swept * std::abs(r);
      else
        t = swept - arc < 2 * kPi - swept ? p.length : 0;  // beyond the arc: the nearer end
    }
    t = std::clamp(t, lo, hi);
    const Point2 at = p.at(t);
    const double d = std::hypot(q.x - at.x, q.y - at.y);
    if (d < best_d) best_d = d, best_s = p.s0 + t;
  }
  const Pose on = pose_at(best_s);
  const double lateral = -std::sin(on.yaw) * (q.x - on.x) + std::cos(on.yaw) * (q.y - on.y);
  return {best_s, lateral};
}

std::vector<Pose> TeachPath::sample(double spacing_m) const {
  std::vector<Pose> out;
  if (!(spacing_m > 0)) throw std::invalid_argument("TeachPath::sample: spacing must be positive");
  for (double s = 0; s < length_m_; s += spacing_m) out.push_back(pose_at(s));
  out.push_back(pose_at(length_m_));
  return out;
}

Pose teach_start_pose(const TeachSpec& teach) {
  const auto& path = teach.path;
  const bool has_segment = std::any_of(path.begin(), path.end(), [&](const Point2& p) {
    return std::hypot(p.x - path[0].x, p.y - path[0].y) > kTiny;  // as TeachPath drops repeats
  });
  if (has_segment) return TeachPath(teach).pose_at(0);
  const Point2 first = path.empty() ? Point2{} : path[0];
  return {first.x, first.y, teach.altitude_m, 0};
}

TeachAutopilot::TeachAutopilot(const World& world)
    : path_(world.teach),
      speed_mps_(world.teach.speed_mps),
      max_speed_mps_(world.vehicle.max_speed_mps),
      max_yaw_rate_rps_(deg_to_rad(world.vehicle.max_yaw_rate_dps)),
      response_time_s_(world.vehicle.response_time_s) {}

VelocityCommand TeachAutopilot::command(const Pose& T) {
  if (finished_) return VelocityCommand::hover();
  // Progress is searched near the last one only, so that a crossing or repeated section of the
  // route cannot make it jump.
  const auto proj = path_.project({T.x, T.y}, progress_m_ - 0.3, progress_m_ + 0.5);
  progress_m_ = std::max(progress_m_, proj.s);
  const double left = path_.length_m() - progress_m_;
  if (left < kFinished_m) {
    finished_ = true;
    return VelocityCommand::hover();
  }
  const double speed = std::min(speed_mps_, kStopGain * left + 0.01);
  const double ahead = progress_m_ + speed * response_time_s_;  // compensates the response lag
  const Pose on = path_.pose_at(proj.s), lead = path_.pose_at(ahead);

  // Wanted world velocity: along the path, back towards it sideways.
  const double side = -kLateralGain * proj.lateral_m;
  const double vx = speed * std::cos(on.yaw) - side * std::sin(on.yaw);
  const double vy = speed * std::sin(on.yaw) + side * std::cos(on.yaw);
  const double c = std::cos(T.yaw), s = std::sin(T.yaw);
  const double yaw_rate = path_.curvature_at(ahead) * speed + kHeadingGain * std::remainder(lead.yaw - T.yaw, 2 * kPi);

  VelocityCommand cmd;
  cmd.forward = std::clamp((c * vx + s * vy) / max_speed_mps_, -1.0, 1.0);
  cmd.lateral = std::clamp((-s * vx + c * vy) / max_speed_mps_, -1.0, 1.0);
  cmd.vertical = std::clamp(kAltitudeGain * (path_.altitude_m() - T.z) / max_speed_mps_, -1.0, 1.0);
  cmd.yaw_rate = std::clamp(yaw_rate / max_yaw_rate_rps_, -1.0, 1.0);
  return cmd;
}

}  // namespace semvtr
