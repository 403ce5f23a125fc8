// World files (drone/include/semvtr/drone/world.hpp): any JSON text either fails with
// std::invalid_argument or gives a world the simulator can use: finite numbers, a proper
// arena, COCO classes, at least two waypoints and one repeat altitude.

#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "fuzz_support.hpp"
#include "semvtr/core/coco.hpp"
#include "semvtr/drone/world.hpp"

namespace {

using namespace semvtr;

bool finite(std::initializer_list<double> values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}
bool finite(const Point2& p) { return finite({p.x, p.y}); }
bool finite(const Point3& p) { return finite({p.x, p.y, p.z}); }

void check_objects(const World& w) {
  for (const Wall& wall : w.walls) FUZZ_CHECK(finite(wall.from) && finite(wall.to) && finite({wall.height_m}));
  for (const WorldObject& o : w.objects) {
    FUZZ_CHECK(coco_class_name(o.class_id) == o.class_name);
    FUZZ_CHECK(finite(o.position) && finite(o.size) && finite({o.yaw_deg, o.detectability}));
    FUZZ_CHECK(!o.appearance || o.appearance->picture);  // a picture loads or the world fails
  }
  if (const auto& l = w.render.lighting) {
    FUZZ_CHECK(l->exposure > 0 && l->noise_sigma >= 0 && finite({l->tint[0], l->tint[1], l->tint[2]}));
    for (const Spot& s : l->spots) FUZZ_CHECK(s.radius_m > 0 && s.gain >= 0 && finite(s.position));
  }
}

void check_models(const World& w) {
  const CameraModel& c = w.camera;
  FUZZ_CHECK(c.width_px > 0 && c.height_px > 0 && finite({c.hfov_deg, c.pitch_deg, c.fps}));
  const DetectorModel& d = w.detector;
  FUZZ_CHECK(finite({d.rate_hz, d.recall, d.min_box_px, d.min_visible_fraction, d.bbox_sigma, d.confidence.mean,
                     d.confidence.sigma, d.false_positives_per_frame}));
  const VehicleModel& v = w.vehicle;
  FUZZ_CHECK(finite({v.max_speed_mps, v.max_yaw_rate_dps, v.response_time_s, v.drift_sigma_mps, v.radius_m}));
}

void check_flights(const World& w) {
  FUZZ_CHECK(w.teach.path.size() >= 2 && !w.repeat.altitudes_m.empty());
  for (const Point2& p : w.teach.path) FUZZ_CHECK(finite(p));
  FUZZ_CHECK(finite({w.teach.altitude_m, w.teach.speed_mps, w.teach.corner_radius_m}));
  for (double a : w.repeat.altitudes_m) FUZZ_CHECK(finite({a}));
  FUZZ_CHECK(finite({w.repeat.start_radius_m, w.repeat.success_radius_m, w.repeat.time_limit_factor}));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto json = nlohmann::json::parse(data, data + size, nullptr, false);
  if (json.is_discarded()) return 0;
  World w;
  try {
    w = parse_world(json, "fuzz.json");
  } catch (const std::invalid_argument&) {
    return 0;
  }
  FUZZ_CHECK(finite(w.arena.min) && finite(w.arena.max) && finite({w.arena.ceiling_m}));
  FUZZ_CHECK(w.arena.min.x < w.arena.max.x && w.arena.min.y < w.arena.max.y);
  check_objects(w);
  check_models(w);
  check_flights(w);
  return 0;
}
