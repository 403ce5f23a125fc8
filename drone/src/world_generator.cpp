#include "semvtr/drone/world_generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "detail/geometry.hpp"
#include "detail/random.hpp"
#include "generator/layout.hpp"
#include "semvtr/core/angles.hpp"
#include "semvtr/core/seed_mix.hpp"
#include "semvtr/drone/repeat_start.hpp"
#include "semvtr/drone/simulator.hpp"
#include "semvtr/drone/teach_path.hpp"

namespace semvtr {
namespace {

using generator::Layout;
using generator::Rng;

struct KindEntry {
  WorldKindInfo info;
  Layout (*layout)(Rng&);
};

const std::vector<KindEntry>& kind_table() {
  static const std::vector<KindEntry> kinds = {
      {{WorldKind::room, "room", "an arena-sized room (8-12 x 5-8 m), furniture along the walls, often a divider", 8,
        12, 5, 8, false},
       generator::room_layout},
      {{WorldKind::hall, "hall", "a hall (15-30 x 10-18 m), furniture along the walls and in islands, an L or U route",
        15, 30, 10, 18, false},
       generator::hall_layout},
      {{WorldKind::corridor, "corridor",
        "a corridor (20-40 x 2-4 m) flown straight, the same few classes on both sides", 20, 40, 2, 4, false},
       generator::corridor_layout},
      {{WorldKind::warehouse, "warehouse",
        "racks in rows (aisles 3.4-4.4 m apart), two or three classes, a route through 2-3 aisles", 14, 24, 10, 21,
        false},
       generator::warehouse_layout},
      {{WorldKind::outdoor, "outdoor",
        "a park (30-60 x 20-40 m), sparse street furniture, flown at 2.5-3.5 m, a harder detector", 30, 60, 20, 40,
        true},
       generator::outdoor_layout},
      {{WorldKind::loop, "loop", "an office floor round a block (11-16 x 7-10 m), the route passes a stretch twice", 11,
        16, 7, 10, false},
       generator::loop_layout},
  };
  return kinds;
}

double clearance_of(const World& w, const GeneratorConfig& c) { return w.vehicle.radius_m + c.clearance_margin_m; }

// Expected detections of one object from one pose (0 when the detector could not see it).
double expected_detection(const Simulator& sim, const WorldObject& o) {
  const ObjectView v = sim.view_of(o);
  const auto& d = sim.world().detector;
  if (v.visible_fraction < d.min_visible_fraction || v.visible_fraction <= 0) return 0;
  if (v.box.x2 - v.box.x1 < d.min_box_px || v.box.y2 - v.box.y1 < d.min_box_px) return 0;
  return d.recall * o.detectability * d.class_recall_of(o.class_name);
}

// Adds one object that pose `at` sees, ahead and to one side, inside the lower part of the view
// where whole objects fit; false when none fits.
bool mend_at(World& w, const Layout& layout, const Pose& at, Simulator& sim, const GeneratorConfig& c, Rng& rng) {
  sim.set_pose(at);
  const double alt = w.teach.altitude_m;
  for (int tries = 0; tries < 200; ++tries) {
    const auto& name = layout.mend_classes[detail::uniform_index(rng, layout.mend_classes.size())];
    WorldObject o = generator::draw_object(rng, name);
    const double ahead = detail::uniform(rng, 1.2, 3.5) * alt;
    const double near = clearance_of(w, c) + o.size.y / 2 + 0.1;
    const double side = detail::uniform01(rng) < 0.5 ? -1 : 1;
    const double lateral = side * detail::uniform(rng, near, std::max(near, 0.7 * ahead));
    const double cx = std::cos(at.yaw), sy = std::sin(at.yaw);
    o.position.x = at.x + ahead * cx - lateral * sy;
    o.position.y = at.y + ahead * sy + lateral * cx;
    o.yaw_deg = rad_to_deg(at.yaw) + (detail::uniform01(rng) < 0.5 ? 0 : 90);
    o.id = generator::object_id(w, name);
    if (expected_detection(sim, o) <= 0 || !generator::placeable(w, o, clearance_of(w, c))) continue;
    w.objects.push_back(o);
    return true;
  }
  return false;
}

// The samples of the first run of thin samples longer than max_thin_m, empty when there is none.
std::vector<std::size_t> first_thin_run(const std::vector<double>& counts, const GeneratorConfig& c) {
  std::vector<std::size_t> run;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] < c.min_expected_objects) {
      run.push_back(i);
      continue;
    }
    if (static_cast<double>(run.size()) * c.density_spacing_m > c.max_thin_m) return run;
    run.clear();
  }
  return static_cast<double>(run.size()) * c.density_spacing_m > c.max_thin_m ? run : std::vector<std::size_t>{};
}

// Adds objects where the route shows too little; the reason when a stretch cannot be mended.
std::optional<std::string> mend(World& w, const Layout& layout, const GeneratorConfig& c, Rng& rng) {
  const TeachPath path(w.teach);
  const auto poses = path.sample(c.density_spacing_m);
  auto counts = expected_objects_along_path(w, c.density_spacing_m);
  Simulator sim(w, 0);
  for (int added = 0;; ++added) {
    const auto run = first_thin_run(counts, c);
    if (run.empty()) return std::nullopt;
    const std::string where =
        "a thin stretch at " + std::to_string(static_cast<int>(run[0] * c.density_spacing_m)) + " m";
    if (added == c.max_added_objects) return where + " after " + std::to_string(added) + " objects added";
    const bool mended =
        std::any_of(run.begin(), run.end(), [&](std::size_t i) { return mend_at(w, layout, poses[i], sim, c, rng); });
    if (!mended) return where + " could not be mended";
    for (std::size_t k = 0; k < poses.size(); ++k) {
      sim.set_pose(poses[k]);
      counts[k] += expected_detection(sim, w.objects.back());
    }
  }
}

// The largest start disc up to the drawn radius that is inside the arena and mostly clear.
void fit_start_disc(World& w, const GeneratorConfig& c) {
  const Point2 s = w.teach.path.front();
  const auto& a = w.arena;
  const double edge = std::min({s.x - a.min.x, a.max.x - s.x, s.y - a.min.y, a.max.y - s.y}) - w.vehicle.radius_m;
  w.repeat.start_radius_m = std::max(0.0, std::min(w.repeat.start_radius_m, edge - 0.01));
  while (w.repeat.start_radius_m > 0.3 && start_disc_clear_fraction(w) < c.min_start_clear_fraction)
    w.repeat.start_radius_m *= 0.85;
}

// Some classes the detector finds less often in this place (lighting, angle), as in the
// spotlights world.
void draw_class_recall(World& w, Rng& rng) {
  if (w.objects.empty() || detail::uniform01(rng) < 0.5) return;
  const auto& o = w.objects[detail::uniform_index(rng, w.objects.size())];
  w.detector.class_recall[o.class_name] = detail::uniform(rng, 0.6, 0.9);
}

// A world, or why this draw failed.
struct Attempt {
  std::optional<World> world;
  std::string failure;
};

Attempt attempt(const KindEntry& kind, Rng& rng, const GeneratorConfig& c) {
  Layout layout = kind.layout(rng);
  World& w = layout.world;
  generator::place_lanes(w, layout.lanes, clearance_of(w, c), rng);
  generator::mirror(w, detail::uniform01(rng) < 0.5, detail::uniform01(rng) < 0.5);
  if (const double d = path_clearance_m(w); d < clearance_of(w, c) - 1e-9)
    return {std::nullopt, "the path passes " + std::to_string(d) + " m from an obstacle"};
  draw_class_recall(w, rng);
  if (auto why = mend(w, layout, c, rng)) return {std::nullopt, *why};
  fit_start_disc(w, c);
  return {w, ""};
}

}  // namespace

const std::vector<WorldKindInfo>& world_kinds() {
  static const std::vector<WorldKindInfo> infos = [] {
    std::vector<WorldKindInfo> out;
    for (const auto& k : kind_table()) out.push_back(k.info);
    return out;
  }();
  return infos;
}

const WorldKindInfo& world_kind_info(WorldKind kind) {
  for (const auto& k : world_kinds())
    if (k.kind == kind) return k;
  throw std::invalid_argument("unknown world kind");
}

std::optional<WorldKind> world_kind_named(std::string_view name) {
  for (const auto& k : world_kinds())
    if (k.name == name) return k.kind;
  return std::nullopt;
}

World generate_world(WorldKind kind, std::uint64_t seed, const GeneratorConfig& config) {
  const auto& entry =
      *std::find_if(kind_table().begin(), kind_table().end(), [&](const KindEntry& k) { return k.info.kind == kind; });
  const std::string name = std::string(entry.info.name) + "-" + std::to_string(seed);
  Rng rng(mix_seed(seed * 8 + static_cast<std::uint64_t>(kind)));
  std::string failure;
  for (int a = 0; a < config.max_attempts; ++a) {
    auto [w, why] = attempt(entry, rng, config);
    failure = why;
    if (!w) continue;
    w->name = name;
    w->description = "generated: semvtr world generate --kind " + std::string(entry.info.name) + " --seed " +
                     std::to_string(seed) + " (" + std::string(entry.info.summary) + ")";
    w->source = "generated:" + name;
    return *w;
  }
  throw std::runtime_error("world generator: no valid " + name + " in " + std::to_string(config.max_attempts) +
                           " attempts (the last: " + failure + ")");
}

double path_clearance_m(const World& world) {
  const TeachPath path(world.teach);
  const auto& a = world.arena;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : path.sample(0.05)) {
    const Point2 q{p.x, p.y};
    best = std::min({best, q.x - a.min.x, a.max.x - q.x, q.y - a.min.y, a.max.y - q.y});
    for (const auto& w : world.walls) best = std::min(best, detail::distance_to_segment(q, w.from, w.to));
    for (const auto& o : world.objects) best = std::min(best, detail::distance_to_footprint(q, o));
  }
  return best;
}

std::vector<double> expected_objects_along_path(const World& world, double spacing_m) {
  const TeachPath path(world.teach);
  Simulator sim(world, 0);
  std::vector<double> out;
  for (const auto& pose : path.sample(spacing_m)) {
    sim.set_pose(pose);
    double n = 0;
    for (const auto& o : world.objects) n += expected_detection(sim, o);
    out.push_back(n);
  }
  return out;
}

double start_disc_clear_fraction(const World& world) {
  const Point2 s = world.teach.path.front();
  const double r = world.repeat.start_radius_m, step = std::max(0.02, r / 12);
  int inside = 0, clear = 0;
  for (double x = -r; x <= r; x += step)
    for (double y = -r; y <= r; y += step) {
      if (x * x + y * y > r * r) continue;
      ++inside;
      clear += clear_of_obstacles(world, {s.x + x, s.y + y});
    }
  return inside ? static_cast<double>(clear) / inside : 1.0;
}

bool start_disc_inside_arena(const World& world) {
  const Point2 s = world.teach.path.front();
  const double r = world.repeat.start_radius_m + world.vehicle.radius_m;
  const auto& a = world.arena;
  return s.x - r >= a.min.x && s.x + r <= a.max.x && s.y - r >= a.min.y && s.y + r <= a.max.y;
}

}  // namespace semvtr
