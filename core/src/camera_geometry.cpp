#include "semvtr/core/camera_geometry.hpp"

#include <algorithm>
#include <cmath>

#include "semvtr/core/angles.hpp"

namespace semvtr {
namespace {

constexpr double kMinDrop_m = 0.2;
constexpr double kMinDownAngle_rad = deg_to_rad(3.0);
// Bearings turned past this lie behind the image plane's usable part: pinned there, far outside.
constexpr double kMaxBearing_rad = deg_to_rad(80.0);

double turned_u(double u, double turn_rad, double cx, double focal) {
  const double bearing = std::atan((u - cx) / focal) + turn_rad;  // right of the axis positive
  return cx + focal * std::tan(std::clamp(bearing, -kMaxBearing_rad, kMaxBearing_rad));
}

}  // namespace

double focal_px(int width_px, const CameraLens& lens) {
  return 0.5 * width_px / std::tan(deg_to_rad(0.5 * lens.hfov_deg));
}

std::optional<ViewHeights> view_heights(const CameraLens& camera, std::optional<double> now_m,
                                        std::optional<double> taught_m) {
  if (!now_m || !taught_m) return std::nullopt;
  return ViewHeights{camera, *now_m, *taught_m};
}

std::optional<double> range_at_row(double row_px, double drop_m, CameraSize image, const CameraLens& lens,
                                   double min_down_rad) {
  if (image.width_px <= 0) return std::nullopt;
  const double down =
      deg_to_rad(-lens.pitch_deg) + std::atan((row_px - 0.5 * image.height_px) / focal_px(image.width_px, lens));
  if (down < min_down_rad) return std::nullopt;
  return drop_m / std::tan(down);
}

std::optional<double> range_from_top(const Box& box, double drop_m, CameraSize image, const CameraLens& lens,
                                     double border_px) {
  if (box.y1 <= border_px || drop_m < kMinDrop_m) return std::nullopt;
  return range_at_row(box.y1, drop_m, image, lens, kMinDownAngle_rad);
}

Scene turned_view(const Scene& scene, double turn_rad, CameraSize image, const CameraLens& lens) {
  Scene out = scene;
  if (image.width_px <= 0 || turn_rad == 0) return out;
  const double cx = 0.5 * image.width_px, focal = focal_px(image.width_px, lens);
  for (auto& o : out.objects) {
    // Turning left (counter-clockwise) moves what the camera sees to the right.
    o.box.x1 = static_cast<float>(turned_u(o.box.x1, turn_rad, cx, focal));
    o.box.x2 = static_cast<float>(turned_u(o.box.x2, turn_rad, cx, focal));
  }
  return out;
}

}  // namespace semvtr
