// The object catalogue and what every kind shares (camera, vehicle, detector, repeat).

#include <algorithm>
#include <array>
#include <stdexcept>

#include "detail/random.hpp"
#include "generator/layout.hpp"
#include "semvtr/core/coco.hpp"

namespace semvtr::generator {
namespace {

// Nominal sizes near the COCO typical sizes the pipeline's depth priors assume (core/coco.cpp),
// base heights (a tv on a stand, a clock on a wall, a sign on its pole) and detectability.
struct Entry {
  const char* class_name;
  double width, depth, height;
  double z_min, z_max;
  double detect_min, detect_max;
};

constexpr std::array<Entry, 24> kCatalogue = {{
    {"chair", 0.5, 0.5, 0.9, 0, 0, 0.85, 0.95},
    {"couch", 1.8, 0.85, 0.85, 0, 0, 0.85, 0.95},
    {"potted plant", 0.45, 0.45, 0.9, 0, 0, 0.85, 0.95},
    {"tv", 1.0, 0.1, 0.6, 0.75, 1.2, 0.9, 0.97},
    {"dining table", 1.4, 0.8, 0.75, 0, 0, 0.8, 0.9},
    {"refrigerator", 0.75, 0.7, 1.75, 0, 0, 0.85, 0.95},
    {"suitcase", 0.45, 0.28, 0.65, 0, 0, 0.75, 0.85},
    {"backpack", 0.35, 0.25, 0.5, 0, 0, 0.75, 0.85},
    {"bench", 1.5, 0.45, 0.8, 0, 0, 0.8, 0.9},
    {"clock", 0.3, 0.05, 0.3, 1.6, 2.0, 0.75, 0.85},
    {"vase", 0.25, 0.25, 0.35, 0, 0, 0.65, 0.75},
    {"teddy bear", 0.35, 0.3, 0.45, 0, 0, 0.8, 0.9},
    {"umbrella", 1.0, 1.0, 1.0, 0, 0, 0.85, 0.95},
    {"bicycle", 1.7, 0.5, 1.0, 0, 0, 0.8, 0.9},
    {"bottle", 0.08, 0.08, 0.25, 0.7, 0.8, 0.55, 0.65},
    {"fire hydrant", 0.3, 0.3, 0.7, 0, 0, 0.8, 0.9},
    {"stop sign", 0.75, 0.05, 0.75, 1.4, 1.7, 0.85, 0.95},
    {"parking meter", 0.3, 0.25, 1.3, 0, 0, 0.75, 0.85},
    {"car", 4.5, 1.8, 1.5, 0, 0, 0.9, 0.97},
    {"traffic light", 0.35, 0.3, 0.9, 2.2, 2.6, 0.8, 0.9},
    {"truck", 6.0, 2.3, 3.0, 0, 0, 0.9, 0.97},
    {"motorcycle", 2.0, 0.7, 1.1, 0, 0, 0.8, 0.9},
    {"laptop", 0.35, 0.25, 0.25, 0.7, 0.8, 0.7, 0.8},
    {"book", 0.2, 0.05, 0.25, 0.7, 1.2, 0.5, 0.6},
}};

const Entry& entry(const std::string& class_name) {
  for (const auto& e : kCatalogue)
    if (class_name == e.class_name) return e;
  throw std::invalid_argument("world generator: no catalogue entry for class '" + class_name + "'");
}

DetectorModel draw_detector(Rng& rng, bool outdoor) {
  using detail::uniform;
  DetectorModel d;
  d.rate_hz = 15;
  d.min_box_px = 14;
  d.min_visible_fraction = 0.4;
  // Indoors around the shared worlds (recall 0.8-0.92, sigma 0.04-0.05, confidence 0.7-0.78,
  // 0.05 false positives); outdoors a harder scene: smaller boxes, clutter, sun and shade.
  d.recall = outdoor ? uniform(rng, 0.72, 0.85) : uniform(rng, 0.82, 0.95);
  d.bbox_sigma = outdoor ? uniform(rng, 0.05, 0.07) : uniform(rng, 0.035, 0.05);
  d.confidence.mean = outdoor ? uniform(rng, 0.66, 0.74) : uniform(rng, 0.7, 0.8);
  d.confidence.sigma = outdoor ? uniform(rng, 0.12, 0.16) : uniform(rng, 0.1, 0.14);
  d.false_positives_per_frame = outdoor ? uniform(rng, 0.1, 0.25) : uniform(rng, 0.03, 0.08);
  if (outdoor)
    d.confusions = {{"car", "truck", uniform(rng, 0.02, 0.06)}, {"bench", "chair", uniform(rng, 0.01, 0.04)}};
  else
    d.confusions = {{"chair", "couch", uniform(rng, 0.01, 0.03)},
                    {"tv", "laptop", uniform(rng, 0.02, 0.04)},
                    {"vase", "bottle", uniform(rng, 0.03, 0.06)}};
  return d;
}

}  // namespace

WorldObject draw_object(Rng& rng, const std::string& class_name) {
  using detail::uniform;
  const Entry& e = entry(class_name);
  WorldObject o;
  o.class_name = class_name;
  o.class_id = coco_class_id(class_name).value_or(-1);
  o.size = {e.width * uniform(rng, 0.85, 1.15), e.depth * uniform(rng, 0.85, 1.15),
            e.height * uniform(rng, 0.85, 1.15)};
  o.position.z = uniform(rng, e.z_min, e.z_max);
  o.detectability = uniform(rng, e.detect_min, e.detect_max);
  return o;
}

double nominal_depth_m(const std::string& class_name) { return entry(class_name).depth; }

std::vector<std::string> shallow_classes(const std::vector<std::string>& classes, double max_depth_m) {
  std::vector<std::string> out;
  for (const auto& c : classes)
    if (nominal_depth_m(c) * 1.15 <= max_depth_m) out.push_back(c);
  return out;
}

std::vector<std::string> pick_classes(Rng& rng, std::vector<std::string> classes, std::size_t n) {
  std::vector<std::string> out;
  while (out.size() < n && !classes.empty()) {
    const std::size_t i = detail::uniform_index(rng, classes.size());
    out.push_back(classes[i]);
    classes.erase(classes.begin() + static_cast<std::ptrdiff_t>(i));
  }
  return out;
}

World base_world(Rng& rng, bool outdoor) {
  using detail::uniform;
  World w;
  w.format = "semvtr-world/1";
  w.camera = {856, 480, 80.0, outdoor ? uniform(rng, -12.0, -8.0) : -8.0, 30};
  w.detector = draw_detector(rng, outdoor);
  w.vehicle.drift_sigma_mps = outdoor ? uniform(rng, 0.03, 0.06) : uniform(rng, 0.015, 0.03);
  w.teach.altitude_m = outdoor ? uniform(rng, 2.5, 3.0) : uniform(rng, 1.3, 1.7);
  w.teach.speed_mps = outdoor ? uniform(rng, 0.25, 0.3) : 0.22;
  w.teach.corner_radius_m = outdoor ? uniform(rng, 1.0, 2.0) : 0.4;
  // Repeats also start higher, as in the paper's Experiment I (1.5 and 2.1 m).
  w.repeat.altitudes_m = {w.teach.altitude_m, w.teach.altitude_m + (outdoor ? 0.5 : 0.6)};
  w.repeat.random_heading = true;
  w.repeat.success_radius_m = outdoor ? uniform(rng, 0.8, 1.0) : 0.5;
  w.repeat.time_limit_factor = 4;
  return w;
}

}  // namespace semvtr::generator
