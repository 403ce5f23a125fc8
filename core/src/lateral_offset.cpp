#include "semvtr/core/lateral_offset.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "semvtr/core/coco.hpp"

namespace semvtr {
namespace {

struct Placed {
  double right = 0, ahead = 0;  // metres in a camera's frame
};

// The object's position in a camera's frame: bearing from the focal length, depth from the size
// `size_px` that a `size_m` object has.
Placed place(const Box& b, double size_m, double size_px, CameraSize camera, double focal_px) {
  const double z = focal_px * size_m / size_px;
  return {(b.center_x() - 0.5 * camera.width_px) / focal_px * z, z};
}

// Both views of one object placed with the same size prior (so its error scales both alike):
// the height where both boxes have it whole, else the width (a near object's foot is cut off by
// the image's bottom edge). Empty when the object's bearing itself is cut off.
std::optional<std::pair<Placed, Placed>> place_pair(const ObjectPair& p, CameraSize camera,
                                                    double focal, double border) {
  if (!clear_x(p.now, camera, border) || !clear_x(p.taught, camera, border)) return std::nullopt;
  const bool by_height = clear_y(p.now, camera, border) && clear_y(p.taught, camera, border);
  const double size_m = by_height ? coco_typical_height_m(p.class_id) : coco_typical_width_m(p.class_id);
  if (size_m <= 0) return std::nullopt;
  const auto px = [by_height](const Box& b) { return by_height ? b.height() : b.width(); };
  return std::pair{place(p.now, size_m, px(p.now), camera, focal), place(p.taught, size_m, px(p.taught), camera, focal)};
}

// The answers' consensus: the mean of the largest group within agreement_m of each other, when
// it holds at least min_agreeing objects and more than any other group (a moved object is one
// answer that no other shares).
LateralOffset agreed(std::vector<double> right, bool lone, const LateralOffsetConfig& config, LateralOffset out) {
  std::sort(right.begin(), right.end());
  std::size_t best = 0, best_begin = 0, second = 0;
  for (std::size_t b = 0, e = 0; b < right.size(); ++b) {
    while (e < right.size() && right[e] - right[b] <= config.agreement_m) ++e;
    if (e - b > best) second = best, best = e - b, best_begin = b;
    else if (e - b > second && b >= best_begin + best) second = e - b;
  }
  if ((static_cast<int>(best) < config.min_agreeing && !lone) || second == best) return out;  // too few, or a tie
  double sum = 0;
  for (std::size_t i = best_begin; i < best_begin + best; ++i) sum += right[i];
  out.valid = true;
  out.right_m = sum / static_cast<double>(best);
  return out;
}

}  // namespace

LateralOffset estimate_lateral_offset(const std::vector<ObjectPair>& pairs, CameraSize camera,
                                      double heading_change_rad, const LateralOffsetConfig& config) {
  LateralOffset out;
  if (camera.width_px <= 0 || camera.height_px <= 0) return out;
  const double focal = 0.5 * camera.width_px / std::tan(0.5 * config.camera_hfov_deg * M_PI / 180.0);
  const double c = std::cos(heading_change_rad), s = std::sin(heading_change_rad);
  std::vector<double> right;
  bool unique = false;
  for (const auto& p : pairs) {
    const auto placed = place_pair(p, camera, focal, config.border_px);
    if (!placed) continue;
    unique = p.unique;
    const auto& [now, taught] = *placed;
    // The current camera, turned by the heading change, sits at taught - R * now.
    right.push_back(taught.right - (c * now.right - s * now.ahead));
  }
  out.objects = static_cast<int>(right.size());
  const bool lone = config.trust_lone_object && right.size() == 1 && unique;
  return agreed(std::move(right), lone, config, out);
}

}  // namespace semvtr
