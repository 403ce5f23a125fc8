#pragma once
// The values semvtr remembers and compares: detections, scenes, keyframes, routes.
// Image coordinates are pixels, origin top-left, u right, v down.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "semvtr/core/angles.hpp"

namespace semvtr {

// An axis-aligned image box in pixels; x1 <= x2 and y1 <= y2 for a valid box.
struct Box {
  float x1 = 0, y1 = 0, x2 = 0, y2 = 0;

  float width() const { return x2 - x1; }
  float height() const { return y2 - y1; }
  float area() const { return width() > 0 && height() > 0 ? width() * height() : 0.0f; }
  float center_x() const { return 0.5f * (x1 + x2); }
  float center_y() const { return 0.5f * (y1 + y2); }
  // The box scaled by `factor` about its centre.
  Box scaled(float factor) const;
  bool operator==(const Box&) const = default;
};

// Area of the intersection of two boxes (0 when they do not overlap). Inline: the scene index
// calls it once per posting.
inline float intersection_area(const Box& a, const Box& b) {
  const float w = std::min(a.x2, b.x2) - std::max(a.x1, b.x1);
  const float h = std::min(a.y2, b.y2) - std::max(a.y1, b.y1);
  return (w > 0 && h > 0) ? w * h : 0.0f;
}

// IoU of two boxes grown by `grow` about their centres: the same object one frame later has
// moved by a fraction of its size, even while the drone turns.
float grown_iou(const Box& a, const Box& b, float grow);

// One object reported by a detector: COCO class id (0..79, see coco.hpp) and name.
struct Detection {
  int class_id = -1;
  std::string class_name;
  Box box;
  float confidence = 0;
  bool operator==(const Detection&) const = default;
};

// The detections kept for one frame: the scene descriptor.
struct Scene {
  std::vector<Detection> objects;
  bool operator==(const Scene&) const = default;
};

// World pose of the body when known (simulator ground truth or external tracking).
// x east, y north, z up, metres; yaw counter-clockwise from +x, radians.
struct Pose {
  double x = 0, y = 0, z = 0, yaw = 0;
  bool operator==(const Pose&) const = default;
};

// What the vehicle reports of itself with a frame.
// A horizontal velocity in the world frame (x east, y north), metres per second.
struct WorldVelocity {
  double x = 0, y = 0;
};

struct VehicleState {
  std::optional<Pose> T_world_body;      // when something tracks it (motion capture, the simulator)
  std::optional<double> heading_rad;     // its own yaw estimate (AHRS), counter-clockwise, radians
  std::optional<double> altitude_m;      // its own height above the floor (ultrasound, barometer)
  std::optional<WorldVelocity> v_world;  // its own velocity estimate (optical flow), same frame as heading_rad
};

// The turn from heading `from` to heading `to`, radians in [-pi, pi], counter-clockwise positive.
inline double heading_turn(double to, double from) { return std::remainder(to - from, 2 * std::numbers::pi); }

// Whether a keyframe taught facing `taught` faces within limit_deg of `now`: true when either
// heading is unknown or the limit is off (<= 0). The one test behind every heading gate.
inline bool faces_within(std::optional<double> now, std::optional<double> taught, double limit_deg) {
  if (limit_deg <= 0 || !now || !taught) return true;
  return std::abs(heading_turn(*now, *taught)) <= deg_to_rad(limit_deg);
}

// Strong index into a route's keyframes.
struct KeyframeIndex {
  std::int32_t value = 0;
  auto operator<=>(const KeyframeIndex&) const = default;
};

struct Keyframe {
  Scene scene;
  double timestamp_s = 0;             // seconds since the start of teaching
  std::optional<Pose> T_world_body;   // pose when known, else empty
  std::optional<double> heading_rad;  // the vehicle's own yaw estimate (AHRS), when it reported one
  std::optional<double> altitude_m;   // the vehicle's own altitude estimate, when it reported one
  std::optional<double> odometer_m;   // its own path length since the teach began (odometer.hpp), when known
  bool operator==(const Keyframe&) const = default;
};

struct CameraSize {
  int width_px = 0, height_px = 0;
  bool operator==(const CameraSize&) const = default;
};

// Whether a box keeps its left and right (clear_x) or top and bottom (clear_y) sides more than
// border_px inside the image, with a positive size: a side on the edge was cut off by the image.
bool clear_x(const Box& b, CameraSize camera, double border_px);
bool clear_y(const Box& b, CameraSize camera, double border_px);

// A later repeat of a route kept beside its teach (multi-experience repeat, experience.hpp):
// keyframes[k] is what that repeat saw where it matched taught keyframe k, with an empty scene
// where it matched none; always as many keyframes as the route it belongs to.
struct Experience {
  std::string id;  // the store's name for it ("" for one not stored)
  std::vector<Keyframe> keyframes;
  bool operator==(const Experience&) const = default;
};

// A taught route: ordered keyframes, the camera they were seen with, metadata.
struct Route {
  std::string name;
  CameraSize camera;
  std::vector<Keyframe> keyframes;
  // Later experiences of the same keyframes: the matcher scores each keyframe by its best scene
  // of the teach and these. Empty (the default): the teach alone, as before.
  std::vector<Experience> experiences;
  bool operator==(const Route&) const = default;

  std::size_t size() const { return keyframes.size(); }
  const Keyframe& at(KeyframeIndex i) const { return keyframes.at(static_cast<std::size_t>(i.value)); }
};

// Like the Bebop's PCMD: fractions -1..1 of the vehicle's maximum forward / lateral (left
// positive) / vertical (up positive) speed and yaw rate (counter-clockwise positive).
struct VelocityCommand {
  double forward = 0, lateral = 0, vertical = 0, yaw_rate = 0;
  static VelocityCommand hover() { return {}; }
  bool operator==(const VelocityCommand&) const = default;
};

}  // namespace semvtr
