#include "detail/geometry.hpp"

#include <algorithm>
#include <cmath>

#include "semvtr/core/angles.hpp"

namespace semvtr::detail {

PinholeCamera::PinholeCamera(const CameraModel& model, const Pose& T_world_body)
    : eye_{T_world_body.x, T_world_body.y, T_world_body.z},
      cos_yaw_(std::cos(T_world_body.yaw)),
      sin_yaw_(std::sin(T_world_body.yaw)),
      cos_pitch_(std::cos(model.pitch_deg * kRadiansPerDegree)),
      sin_pitch_(std::sin(model.pitch_deg * kRadiansPerDegree)),
      f_(0.5 * model.width_px / std::tan(0.5 * model.hfov_deg * kRadiansPerDegree)),
      cx_(0.5 * model.width_px),
      cy_(0.5 * model.height_px),
      width_(model.width_px),
      height_(model.height_px) {}

Point3 PinholeCamera::to_camera(const Point3& world) const {
  const double dx = world.x - eye_.x, dy = world.y - eye_.y, dz = world.z - eye_.z;
  const double forward = cos_yaw_ * dx + sin_yaw_ * dy;  // body x
  const double left = -sin_yaw_ * dx + cos_yaw_ * dy;    // body y
  // Pitch about the body's left axis: positive pitch raises the optical axis.
  const double along = cos_pitch_ * forward + sin_pitch_ * dz;
  const double up = -sin_pitch_ * forward + cos_pitch_ * dz;
  return {-left, -up, along};
}

Point3 PinholeCamera::ray_to_world(const Point2& px) const {
  const double left = -(px.x - cx_) / f_, up = -(px.y - cy_) / f_, along = 1;
  const double forward = cos_pitch_ * along - sin_pitch_ * up;
  const double dz = sin_pitch_ * along + cos_pitch_ * up;
  return {cos_yaw_ * forward - sin_yaw_ * left, sin_yaw_ * forward + cos_yaw_ * left, dz};
}

Point3 at_near(const Point3& in, const Point3& out, double near_m) {
  const double t = (in.z - near_m) / (in.z - out.z);
  return {in.x + t * (out.x - in.x), in.y + t * (out.y - in.y), near_m};
}

std::vector<Point3> clip_near(const std::vector<Point3>& poly, double near_m) {
  std::vector<Point3> out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Point3& a = poly[i];
    const Point3& b = poly[(i + 1) % poly.size()];
    const bool a_in = a.z >= near_m, b_in = b.z >= near_m;
    if (a_in) out.push_back(a);
    if (a_in != b_in) out.push_back(a_in ? at_near(a, b, near_m) : at_near(b, a, near_m));
  }
  return out;
}

Point3 box_point(const WorldObject& o, double fx, double fy, double fz) {
  const double lx = (fx - 0.5) * o.size.x, ly = (fy - 0.5) * o.size.y;
  const double c = std::cos(o.yaw_deg * kRadiansPerDegree), s = std::sin(o.yaw_deg * kRadiansPerDegree);
  return {o.position.x + c * lx - s * ly, o.position.y + s * lx + c * ly, o.position.z + fz * o.size.z};
}

bool wall_hides(const Wall& wall, const Point3& eye, const Point3& p) {
  // Solve eye + t (p - eye) = from + u (to - from) in the floor plane.
  const double rx = p.x - eye.x, ry = p.y - eye.y;
  const double sx = wall.to.x - wall.from.x, sy = wall.to.y - wall.from.y;
  const double denom = rx * sy - ry * sx;
  if (std::abs(denom) < 1e-12) return false;  // parallel: the sight line never crosses it
  const double qx = wall.from.x - eye.x, qy = wall.from.y - eye.y;
  const double t = (qx * sy - qy * sx) / denom;
  const double u = (qx * ry - qy * rx) / denom;
  if (t <= 1e-9 || t >= 1 - 1e-9 || u < 0 || u > 1) return false;
  const double z = eye.z + t * (p.z - eye.z);
  return z >= 0 && z < wall.height_m;
}

double distance_to_segment(const Point2& p, const Point2& a, const Point2& b) {
  const double sx = b.x - a.x, sy = b.y - a.y;
  const double len2 = sx * sx + sy * sy;
  const double t = len2 > 0 ? std::clamp(((p.x - a.x) * sx + (p.y - a.y) * sy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(p.x - (a.x + t * sx), p.y - (a.y + t * sy));
}

double distance_to_footprint(const Point2& p, const WorldObject& o) {
  // In the object's own frame the footprint is an axis-aligned rectangle.
  const double c = std::cos(o.yaw_deg * kRadiansPerDegree), s = std::sin(o.yaw_deg * kRadiansPerDegree);
  const double dx = p.x - o.position.x, dy = p.y - o.position.y;
  const double lx = std::abs(c * dx + s * dy) - 0.5 * o.size.x;
  const double ly = std::abs(-s * dx + c * dy) - 0.5 * o.size.y;
  return std::hypot(std::max(lx, 0.0), std::max(ly, 0.0));
}

}  // namespace semvtr::detail
