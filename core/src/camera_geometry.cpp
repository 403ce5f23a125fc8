#include "semvtr/core/camera_geometry.hpp"

#include <cmath>

namespace semvtr {
namespace {

constexpr double kMinDrop_m = 0.2;
constexpr double kMinDownAngle_rad = 3.0 * M_PI / 180.0;

}  // namespace

double focal_px(int width_px, const CameraLens& lens) {
  return 0.5 * width_px / std::tan(0.5 * lens.hfov_deg * M_PI / 180.0);
}

std::optional<double> range_from_top(const Box& box, double drop_m, CameraSize image, const CameraLens& lens,
                                     double border_px) {
  if (box.y1 <= border_px || drop_m < kMinDrop_m || image.width_px <= 0) return std::nullopt;
  const double down = -lens.pitch_deg * M_PI / 180.0 +
                      std::atan((box.y1 - 0.5 * image.height_px) / focal_px(image.width_px, lens));
  if (down < kMinDownAngle_rad) return std::nullopt;
  return drop_m / std::tan(down);
}

}  // namespace semvtr
