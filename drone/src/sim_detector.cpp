// The simulated object detector of world-format.md ("Detector model").
#include <algorithm>
#include <limits>

#include "detail/geometry.hpp"
#include "detail/random.hpp"
#include "semvtr/core/coco.hpp"
#include "semvtr/drone/simulator.hpp"

namespace semvtr {
namespace {

constexpr int kGrid = 3;                                              // points per box dimension
constexpr double kMinDepth_m = 1e-3;                                  // "in front of the camera"
constexpr double kMinConfidence = 0.05;                               // confidence draws are clipped to [this, 1]
constexpr double kFalsePositiveMin = 0.02, kFalsePositiveMax = 0.25;  // of the image width

Box clip(Box b, double width, double height) {
  if (b.x1 > b.x2) std::swap(b.x1, b.x2);
  if (b.y1 > b.y2) std::swap(b.y1, b.y2);
  const auto w = static_cast<float>(width), h = static_cast<float>(height);
  return {std::clamp(b.x1, 0.0f, w), std::clamp(b.y1, 0.0f, h), std::clamp(b.x2, 0.0f, w), std::clamp(b.y2, 0.0f, h)};
}

float confidence(std::mt19937_64& rng, const DetectorModel& d) {
  const double c = d.confidence.mean + d.confidence.sigma * detail::normal(rng);
  return static_cast<float>(std::clamp(c, kMinConfidence, 1.0));
}

Detection labelled(int class_id, const Box& box, float conf) {
  return {class_id, std::string(coco_class_name(class_id)), box, conf};
}

}  // namespace

ObjectView Simulator::view_of(const WorldObject& object) const {
  const detail::PinholeCamera camera(world_.camera, pose_);
  double x1 = std::numeric_limits<double>::infinity(), y1 = x1, x2 = -x1, y2 = -x1;
  int visible = 0;
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j)
      for (int k = 0; k < kGrid; ++k) {
        const Point3 p = detail::box_point(object, i / 2.0, j / 2.0, k / 2.0);
        const Point3 c = camera.to_camera(p);
        if (c.z <= kMinDepth_m) continue;
        const Point2 px = camera.project(c);
        if (!camera.in_image(px)) continue;
        const auto hides = [&](const Wall& w) { return detail::wall_hides(w, camera.eye(), p); };
        if (std::any_of(world_.walls.begin(), world_.walls.end(), hides)) continue;
        ++visible;
        x1 = std::min(x1, px.x), y1 = std::min(y1, px.y), x2 = std::max(x2, px.x), y2 = std::max(y2, px.y);
      }
  ObjectView view;
  view.visible_fraction = visible / double(kGrid * kGrid * kGrid);
  if (visible > 0)
    view.box = {static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(x2), static_cast<float>(y2)};
  return view;
}

std::vector<Detection> Simulator::detect() {
  const DetectorModel& d = world_.detector;
  const double width = world_.camera.width_px, height = world_.camera.height_px;
  std::vector<Detection> out;
  for (const auto& o : world_.objects) {
    const ObjectView view = view_of(o);
    if (view.visible_fraction <= 0 || view.visible_fraction < d.min_visible_fraction) continue;
    if (view.box.width() < d.min_box_px || view.box.height() < d.min_box_px) continue;
    const double p_detect = d.recall * o.detectability * d.class_recall_of(o.class_name);
    if (!(detail::uniform01(rng_) < p_detect)) continue;

    const double sx = d.bbox_sigma * view.box.width(), sy = d.bbox_sigma * view.box.height();
    Box b = view.box;
    b.x1 += static_cast<float>(sx * detail::normal(rng_));
    b.x2 += static_cast<float>(sx * detail::normal(rng_));
    b.y1 += static_cast<float>(sy * detail::normal(rng_));
    b.y2 += static_cast<float>(sy * detail::normal(rng_));
    const float conf = confidence(rng_, d);

    int class_id = o.class_id;
    for (const auto& c : d.confusions) {
      if (c.from != o.class_name) continue;
      if (detail::uniform01(rng_) < c.p) {
        class_id = *coco_class_id(c.to);
        break;
      }
    }
    out.push_back(labelled(class_id, clip(b, width, height), conf));
  }
  const int false_positives = detail::poisson(rng_, d.false_positives_per_frame);
  for (int i = 0; i < false_positives && !world_classes_.empty(); ++i) out.push_back(false_positive());
  return out;
}

Detection Simulator::false_positive() {
  const double width = world_.camera.width_px, height = world_.camera.height_px;
  const int class_id = world_classes_[detail::uniform_index(rng_, world_classes_.size())];
  const double w = width * detail::uniform(rng_, kFalsePositiveMin, kFalsePositiveMax);
  const double h = std::min(height, width * detail::uniform(rng_, kFalsePositiveMin, kFalsePositiveMax));
  const double x1 = detail::uniform(rng_, 0, width - w), y1 = detail::uniform(rng_, 0, height - h);
  const Box box{static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(x1 + w), static_cast<float>(y1 + h)};
  return labelled(class_id, box, confidence(rng_, world_.detector));
}

}  // namespace semvtr
