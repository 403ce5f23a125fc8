#include "semvtr/core/similarity.hpp"

#include <algorithm>
#include <cmath>

#include "detail/one_to_one.hpp"
#include "semvtr/core/coco.hpp"

namespace semvtr {

float box_similarity(const Box& a, const Box& b, float alpha) {
  const Box ga = a.scaled(alpha), gb = b.scaled(alpha);
  return detail::grown_dice(ga, ga.area(), gb, gb.area());
}

float object_similarity(const Detection& a, const Detection& b, float alpha) {
  return a.class_id == b.class_id ? box_similarity(a.box, b.box, alpha) : 0.0f;
}

namespace {

SceneMatch match_best(const Scene& current, const Scene& taught, float alpha) {
  SceneMatch out;
  if (current.objects.empty()) return out;
  float sum = 0;
  for (int c = 0; c < static_cast<int>(current.objects.size()); ++c) {
    ObjectMatch best{c, -1, 0.0f};
    for (int t = 0; t < static_cast<int>(taught.objects.size()); ++t) {
      const float s = object_similarity(current.objects[c], taught.objects[t], alpha);
      if (s > best.score) best = {c, t, s};
    }
    if (best.taught >= 0) out.pairs.push_back(best), sum += best.score;
  }
  out.score = sum / static_cast<float>(current.objects.size());
  return out;
}

// Solved class by class (detail/one_to_one.hpp): the same optimum as one assignment over all
// objects, without its O(n^3) over every pair.
SceneMatch match_one_to_one(const Scene& current, const Scene& taught, float alpha) {
  SceneMatch out;
  detail::OneToOne m;
  out.score = detail::match_one_to_one(current, taught, alpha, m);
  for (int r = 0; r < static_cast<int>(current.objects.size()); ++r)
    if (m.taught[static_cast<std::size_t>(r)] >= 0)
      out.pairs.push_back({r, m.taught[static_cast<std::size_t>(r)], m.score[static_cast<std::size_t>(r)]});
  return out;
}

}  // namespace

SceneMatch match_scenes(const Scene& current, const Scene& taught, const SimilarityConfig& config) {
  return config.scene_score == SceneScore::best_match ? match_best(current, taught, config.alpha)
                                                      : match_one_to_one(current, taught, config.alpha);
}

float scene_similarity(const Scene& current, const Scene& taught, const SimilarityConfig& config) {
  return match_scenes(current, taught, config).score;
}

namespace {

// How much nearer a pair's object is now (see median_scale_ratio).
std::optional<double> size_ratio(const Detection& now, const Detection& taught, CameraSize camera, double border,
                                 const std::optional<ViewHeights>& heights) {
  const bool whole = clear_y(now.box, camera, border) && clear_y(taught.box, camera, border);
  if (const double top_m = coco_typical_height_m(now.class_id); !whole && heights && top_m > 0) {
    const auto n = range_from_top(now.box, heights->now_m - top_m, camera, heights->camera, border);
    const auto t = range_from_top(taught.box, heights->taught_m - top_m, camera, heights->camera, border);
    if (n && t) return *t / *n;
  }
  if (clear_x(now.box, camera, border) && clear_x(taught.box, camera, border))
    return now.box.width() / taught.box.width();
  if (whole) return now.box.height() / taught.box.height();
  return std::nullopt;
}

// Whether the pair's box sits where its size ratio puts it: moving along the view axis, an
// image offset from the centre grows as the size does. Half the box's width is allowed besides,
// as a box cut by the image's side has its centre shifted inwards.
bool sits_as_its_size_says(const Box& now, const Box& taught, double ratio, CameraSize camera, double tolerance_px) {
  const double cx = 0.5 * camera.width_px;
  const double predicted = cx + ratio * (taught.center_x() - cx);
  return std::abs(now.center_x() - predicted) <= tolerance_px + 0.5 * now.width();
}

}  // namespace

std::optional<double> median_scale_ratio(const Scene& current, const Scene& taught, CameraSize camera,
                                         const SimilarityConfig& config, double border_px,
                                         const std::optional<ViewHeights>& heights, double position_tolerance_px) {
  const SceneMatch m = match_scenes(current, taught, config);
  std::vector<double> r;
  for (const auto& p : m.pairs) {
    const Detection& now = current.objects[static_cast<std::size_t>(p.current)];
    const Detection& then = taught.objects[static_cast<std::size_t>(p.taught)];
    const auto ratio = size_ratio(now, then, camera, border_px, heights);
    if (!ratio || *ratio <= 0) continue;
    if (position_tolerance_px > 0 && !sits_as_its_size_says(now.box, then.box, *ratio, camera, position_tolerance_px))
      continue;
    r.push_back(*ratio);
  }
  if (r.empty()) return std::nullopt;
  // The lower median: of two objects the smaller, so one that moved closer cannot end a route.
  const auto mid = r.begin() + static_cast<std::ptrdiff_t>((r.size() - 1) / 2);
  std::nth_element(r.begin(), mid, r.end());
  return *mid;
}

Scene merge_scenes(Scene base, const std::vector<const Scene*>& others) {
  for (const Scene* other : others) {
    const std::size_t gathered = base.objects.size();
    for (const auto& o : other->objects) {
      const auto begin = base.objects.begin(), end = begin + static_cast<std::ptrdiff_t>(gathered);
      const bool seen =
          std::any_of(begin, end, [&o](const Detection& b) { return object_similarity(o, b, 1.0f) >= 0.5f; });
      if (!seen) base.objects.push_back(o);
    }
  }
  return base;
}

namespace {
float median_of(std::vector<float> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5f * (*mid + *std::max_element(v.begin(), mid));
}
}  // namespace

Scene median_boxes(Scene base, const std::vector<const Scene*>& others) {
  for (auto& b : base.objects) {
    std::vector<float> x1{b.box.x1}, y1{b.box.y1}, x2{b.box.x2}, y2{b.box.y2};
    for (const Scene* other : others)
      for (const auto& o : other->objects)
        if (object_similarity(o, b, 1.0f) >= 0.5f) {
          x1.push_back(o.box.x1), y1.push_back(o.box.y1), x2.push_back(o.box.x2), y2.push_back(o.box.y2);
          break;
        }
    b.box = Box{median_of(x1), median_of(y1), median_of(x2), median_of(y2)};
  }
  return base;
}

Scene filter_detections(const std::vector<Detection>& detections, const FilterConfig& config) {
  Scene scene;
  for (const auto& d : detections) {
    if (d.confidence < config.min_confidence) continue;
    if (std::find(config.ignore_classes.begin(), config.ignore_classes.end(), d.class_name) !=
        config.ignore_classes.end())
      continue;
    scene.objects.push_back(d);
  }
  return scene;
}

}  // namespace semvtr
