#pragma once
// World geometry shared by the simulator's dynamics, detector and renderer.

#include <array>
#include <vector>

#include "semvtr/core/types.hpp"
#include "semvtr/drone/world.hpp"

namespace semvtr::detail {

// The camera on the body origin (frames documented in simulator.hpp).
class PinholeCamera {
 public:
  PinholeCamera(const CameraModel& model, const Pose& T_world_body);

  // A world point in the optical frame: x right, y down, z along the optical axis.
  Point3 to_camera(const Point3& world) const;
  // Pixel of an optical-frame point with z > 0.
  Point2 project(const Point3& camera) const {
    return {cx_ + f_ * camera.x / camera.z, cy_ + f_ * camera.y / camera.z};
  }
  bool in_image(const Point2& px) const { return px.x >= 0 && px.x <= width_ && px.y >= 0 && px.y <= height_; }
  // The world direction (not normalised) of the ray through pixel `px` (continuous coordinates).
  Point3 ray_to_world(const Point2& px) const;
  Point3 eye() const { return eye_; }
  double focal_px() const { return f_; }
  Point2 principal_point() const { return {cx_, cy_}; }

 private:
  Point3 eye_;
  double cos_yaw_, sin_yaw_, cos_pitch_, sin_pitch_;
  double f_, cx_, cy_, width_, height_;
};

// Sutherland-Hodgman: the part of a convex optical-frame polygon at depth z >= near_m.
std::vector<Point3> clip_near(const std::vector<Point3>& polygon, double near_m);
// The point where segment in-out (in at z >= near_m, out behind it) crosses z = near_m.
Point3 at_near(const Point3& in, const Point3& out, double near_m);

// A point of an object's box at fractions (0..1) of its width, depth and height; (0.5, 0.5, 0) is
// the centre of its base.
Point3 box_point(const WorldObject& object, double fx, double fy, double fz);

// True when the sight line from `eye` to `p` crosses `wall` below its height.
bool wall_hides(const Wall& wall, const Point3& eye, const Point3& p);

double distance_to_segment(const Point2& p, const Point2& a, const Point2& b);
// Horizontal distance from p to the object's footprint rectangle (0 inside it).
double distance_to_footprint(const Point2& p, const WorldObject& object);

}  // namespace semvtr::detail
