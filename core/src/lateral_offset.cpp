#include "semvtr/core/lateral_offset.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "semvtr/core/angles.hpp"
#include "semvtr/core/camera_geometry.hpp"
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

constexpr double kMinBottomDown_rad = deg_to_rad(3.0);  // nearer the horizon a pixel is metres
constexpr double kMinTopDown_rad = deg_to_rad(2.0);
constexpr double kMinTopDrop_m = 0.1;    // a far top edge this far below the camera is read
constexpr double kFloorAgreement = 0.5;  // the near edge within this fraction of the size's depth
constexpr double kMaxExtent_m = 3.0;     // front to back, the most an object spans

// An object standing on the floor seen from `camera_m` above it: its near bottom edge lies where
// the bottom row's ray meets the floor, its far top edge where the top row's meets its height
// (when that lies below the camera; else the box's top is its near edge), the centre between.
// Empty when the bottom row is too near the horizon or the answer disagrees with the size's.
std::optional<Placed> place_on_floor(const Box& b, double height_m, double camera_m, CameraSize camera,
                                     const CameraLens& lens) {
  const double focal = focal_px(camera.width_px, lens);
  const auto near = range_at_row(b.y2, camera_m, camera, lens, kMinBottomDown_rad);
  if (!near || b.height() <= 0) return std::nullopt;
  const double by_size = focal * height_m / b.height();
  if (std::abs(*near - by_size) > kFloorAgreement * by_size) return std::nullopt;  // on a wall or a table
  const double drop_top = camera_m - height_m;
  const auto far =
      drop_top > kMinTopDrop_m ? range_at_row(b.y1, drop_top, camera, lens, kMinTopDown_rad) : std::nullopt;
  const double extent = far ? std::clamp(*far - *near, 0.0, kMaxExtent_m) : 0.0;
  const double ahead = *near + 0.5 * extent, tilt = deg_to_rad(-lens.pitch_deg);
  const double along = std::cos(tilt) * ahead + std::sin(tilt) * (camera_m - 0.5 * height_m);  // on the optical axis
  return Placed{(b.center_x() - 0.5 * camera.width_px) / focal * along, ahead};
}

// Both views of one object placed alike: on the floor when both views allow it, else with the
// same size prior (so its error scales both alike): the height where both boxes have it whole,
// else the width (a near object's foot is cut off by the image's bottom edge). Empty when the
// object's bearing itself is cut off.
std::optional<std::pair<Placed, Placed>> place_pair(const Detection& now, const Detection& taught, CameraSize camera,
                                                    double focal, const std::optional<ViewHeights>& heights,
                                                    const LateralOffsetConfig& config) {
  const double border = config.border_px;
  if (!clear_x(now.box, camera, border) || !clear_x(taught.box, camera, border)) return std::nullopt;
  const bool by_height = clear_y(now.box, camera, border) && clear_y(taught.box, camera, border);
  const double height_m = coco_typical_height_m(now.class_id);
  if (by_height && config.floor_placement && heights && height_m > 0) {
    const auto n = place_on_floor(now.box, height_m, heights->now_m, camera, heights->camera);
    const auto t = place_on_floor(taught.box, height_m, heights->taught_m, camera, heights->camera);
    if (n && t) return std::pair{*n, *t};
  }
  const double size_m = by_height ? height_m : coco_typical_width_m(now.class_id);
  if (size_m <= 0) return std::nullopt;
  const auto px = [by_height](const Box& b) { return by_height ? b.height() : b.width(); };
  return std::pair{place(now.box, size_m, px(now.box), camera, focal),
                   place(taught.box, size_m, px(taught.box), camera, focal)};
}

// One current object taken for one keyframe object of its class, and where that puts the camera.
struct Candidate {
  double right = 0;
  double depth = 0;  // the object's distance from the camera now
  double lever = 0;  // metres the answer moves per radian the heading change is off
  int now = -1, taught = -1;
};

// The slope of the answers against their levers (least squares) and the levers' spread.
struct Slope {
  double value = 0, weight = 0;
};

// The most candidates of [begin, end) that pair objects one to one (augmenting paths: a view
// holds a handful of objects), and the sum of their answers.
class OneToOneGroup {
 public:
  OneToOneGroup(const std::vector<Candidate>& c, std::size_t begin, std::size_t end, std::size_t taught_count)
      : c_(c), begin_(begin), end_(end), owner_(taught_count, -1) {
    for (std::size_t k = begin; k < end; ++k) {
      if (std::any_of(c.begin() + static_cast<std::ptrdiff_t>(begin), c.begin() + static_cast<std::ptrdiff_t>(k),
                      [&](const Candidate& o) { return o.now == c[k].now; }))
        continue;  // each current object is tried once
      seen_.assign(taught_count, false);
      augment(c[k].now);
    }
  }
  int size() const {
    return static_cast<int>(std::count_if(owner_.begin(), owner_.end(), [](int k) { return k >= 0; }));
  }
  // The answers' mean weighted by inverse squared depth: a bearing error (box noise, the compass)
  // displaces an object's answer in proportion to its distance (closer than 0.5 m counts as 0.5 m).
  double weighted_mean() const {
    double sw = 0, swa = 0;
    for_members([&](const Candidate& cand) {
      const double w = 1.0 / std::max(0.25, cand.depth * cand.depth);
      sw += w, swa += w * cand.right;
    });
    return sw > 0 ? swa / sw : 0.0;
  }
  Slope lever_slope() const {
    double n = 0, sl = 0, sa = 0;
    for_members([&](const Candidate& m) { n += 1, sl += m.lever, sa += m.right; });
    if (n < 2) return {};
    double sll = 0, sla = 0;
    for_members([&](const Candidate& m) {
      sll += (m.lever - sl / n) * (m.lever - sl / n), sla += (m.lever - sl / n) * (m.right - sa / n);
    });
    return sll > 1e-9 ? Slope{sla / sll, sll} : Slope{};
  }

 private:
  template <class Fn> void for_members(Fn&& fn) const {
    for (int k : owner_)
      if (k >= 0) fn(c_[static_cast<std::size_t>(k)]);
  }
  bool augment(int now) {
    for (std::size_t k = begin_; k < end_; ++k) {
      const auto t = static_cast<std::size_t>(c_[k].taught);
      if (c_[k].now != now || seen_[t]) continue;
      seen_[t] = true;
      if (owner_[t] < 0 || augment(c_[static_cast<std::size_t>(owner_[t])].now)) {
        owner_[t] = static_cast<int>(k);
        return true;
      }
    }
    return false;
  }
  const std::vector<Candidate>& c_;
  std::size_t begin_, end_;
  std::vector<int> owner_;  // per keyframe object: the candidate that took it
  std::vector<bool> seen_;
};

int count_class(const Scene& scene, int class_id) {
  return static_cast<int>(std::count_if(scene.objects.begin(), scene.objects.end(),
                                        [class_id](const Detection& d) { return d.class_id == class_id; }));
}

}  // namespace

LateralOffset estimate_lateral_offset(const Scene& now, const Scene& taught, CameraSize camera, const CameraLens& lens,
                                      double heading_change_rad, const LateralOffsetConfig& config,
                                      const std::optional<ViewHeights>& heights, std::span<const int> look_alikes) {
  LateralOffset out;
  if (camera.width_px <= 0 || camera.height_px <= 0) return out;
  const double focal = focal_px(camera.width_px, lens);
  const double c = std::cos(heading_change_rad), s = std::sin(heading_change_rad);
  std::vector<Candidate> candidates;
  std::vector<bool> placed(now.objects.size(), false);
  for (std::size_t i = 0; i < now.objects.size(); ++i)
    for (std::size_t j = 0; j < taught.objects.size(); ++j) {
      if (now.objects[i].class_id != taught.objects[j].class_id) continue;
      const auto both = place_pair(now.objects[i], taught.objects[j], camera, focal, heights, config);
      if (!both) continue;
      const auto& [n, t] = *both;
      // The current camera, turned by the heading change, sits at taught - R * now.
      candidates.push_back({t.right - (c * n.right - s * n.ahead), std::hypot(n.right, n.ahead),
                            s * n.right + c * n.ahead, static_cast<int>(i), static_cast<int>(j)});
      placed[i] = true;
    }
  out.objects = static_cast<int>(std::count(placed.begin(), placed.end(), true));
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.right < b.right; });
  // Each run of answers within agreement_m of its first: the best, and the best that shares no
  // answer range with it (a tie between two places is no answer).
  struct Run {
    std::size_t begin, end;
    int size;
    double mean;
    Slope slope;
  };
  std::vector<Run> runs;
  for (std::size_t b = 0, e = 0; b < candidates.size(); ++b) {
    while (e < candidates.size() && candidates[e].right - candidates[b].right <= config.agreement_m) ++e;
    const OneToOneGroup group(candidates, b, e, taught.objects.size());
    runs.push_back({b, e, group.size(), group.weighted_mean(), group.lever_slope()});
  }
  if (runs.empty()) return out;
  const Run best =
      *std::max_element(runs.begin(), runs.end(), [](const Run& a, const Run& b) { return a.size < b.size; });
  const double lo = candidates[best.begin].right, hi = candidates[best.end - 1].right;
  const bool tie = std::any_of(runs.begin(), runs.end(), [&](const Run& r) {
    return r.size == best.size && (candidates[r.end - 1].right < lo || candidates[r.begin].right > hi);
  });
  const auto& only = candidates.front();
  const int only_class = now.objects[static_cast<std::size_t>(only.now)].class_id;
  const bool lone = config.trust_lone_object && candidates.size() == 1 && count_class(now, only_class) == 1 &&
                    count_class(taught, only_class) == 1 &&
                    !std::binary_search(look_alikes.begin(), look_alikes.end(), only_class);
  if ((best.size < config.min_agreeing && !lone) || tie) return out;
  out.valid = true;
  out.right_m = best.mean;
  out.heading_error_rad = best.slope.value;
  out.heading_error_weight_m2 = best.slope.weight;
  return out;
}

}  // namespace semvtr
