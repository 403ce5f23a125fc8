#include "semvtr/drone/world_drift.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "detail/geometry.hpp"
#include "semvtr/core/seed_mix.hpp"
#include "semvtr/drone/teach_path.hpp"

namespace semvtr {
namespace {

bool inside(const WorldObject& o, const Arena& arena) {
  const double r = 0.5 * std::hypot(o.size.x, o.size.y);
  return o.position.x - r >= arena.min.x && o.position.x + r <= arena.max.x && o.position.y - r >= arena.min.y &&
         o.position.y + r <= arena.max.y;
}

double distance_to_path(const WorldObject& o, const std::vector<Point2>& path) {
  double best = std::numeric_limits<double>::infinity();
  for (const Point2& q : path) best = std::min(best, detail::distance_to_footprint(q, o));
  return best;
}

DetectorModel lit(const DetectorModel& day, const World& base, double level, const DriftConfig& c) {
  DetectorModel d = day;
  d.recall = day.recall * (1.0 - 0.13 * level);
  d.bbox_sigma = day.bbox_sigma * (1.0 + 0.25 * level);
  d.confidence.mean = day.confidence.mean - 0.08 * level;
  d.confidence.sigma = day.confidence.sigma + 0.02 * level;
  for (const WorldObject& o : base.objects)
    if (std::max({o.size.x, o.size.y, o.size.z}) < c.small_object_m)
      d.class_recall[o.class_name] = day.class_recall_of(o.class_name) * (1.0 - 0.6 * level);
  return d;
}

}  // namespace

double drift_light_level(int day, std::uint64_t seed) {
  if (day <= 0) return 0.0;
  std::mt19937_64 rng(mix_seed(seed ^ (0x11ULL << 40) ^ static_cast<std::uint64_t>(day)));
  return std::uniform_real_distribution<double>(0.0, 1.0)(rng);
}

World drift_world(const World& base, int day, std::uint64_t seed, const DriftConfig& c) {
  if (day < 0) throw std::invalid_argument("drift_world: day must be 0 or later, not " + std::to_string(day));
  World w = base;
  w.name = base.name + "-day-" + std::to_string(day);
  w.description = "day " + std::to_string(day) + " of a drift series of " + base.name + " (seed " +
                  std::to_string(seed) + "): objects moved and removed progressively, lights changed";
  const std::size_t n = base.objects.size();
  std::mt19937_64 rng(mix_seed(seed));
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  const auto movers = static_cast<std::size_t>(std::lround(c.move_share * static_cast<double>(n)));
  const auto removed = static_cast<std::size_t>(std::lround(c.remove_share * static_cast<double>(n)));
  std::uniform_real_distribution<double> angle(0.0, 2 * std::numbers::pi);
  std::uniform_int_distribution<int> first_day(1, std::max(1, c.days));
  struct Drift {
    double dx = 0, dy = 0;
    int from_day = 0;  // 0: it never moves
    int gone_day = 0;  // 0: it stays
  };
  std::vector<Drift> drift(n);
  for (std::size_t j = 0; j < movers && j < n; ++j) {
    const double a = angle(rng);
    drift[order[j]] = {std::cos(a), std::sin(a), first_day(rng), 0};
  }
  // The removed ones from the other end of the order, so that movers go last.
  for (std::size_t j = 0; j < removed && j < n; ++j)
    drift[order[n - 1 - j]].gone_day = static_cast<int>(std::ceil(
        static_cast<double>((j + 1) * static_cast<std::size_t>(std::max(1, c.days))) / static_cast<double>(removed)));

  std::vector<Point2> path;
  for (const Pose& p : TeachPath(base.teach).sample(0.05)) path.push_back({p.x, p.y});
  for (int d = 1; d <= day; ++d)
    for (std::size_t i = 0; i < n; ++i) {
      if (drift[i].from_day == 0 || d < drift[i].from_day) continue;
      WorldObject next = w.objects[i];
      next.position.x += c.step_m * drift[i].dx;
      next.position.y += c.step_m * drift[i].dy;
      // An object taught nearer than the clearance may still move, but never nearer.
      const double need = std::min(c.min_clearance_m, distance_to_path(w.objects[i], path));
      if (inside(next, w.arena) && distance_to_path(next, path) >= need)
        w.objects[i] = next;
      else
        drift[i].from_day = 0;  // stuck against the path or a wall: it stays there
    }
  std::vector<WorldObject> kept;
  for (std::size_t i = 0; i < n; ++i)
    if (drift[i].gone_day == 0 || day < drift[i].gone_day) kept.push_back(w.objects[i]);
  w.objects = std::move(kept);

  const double level = c.lights ? drift_light_level(day, seed) : 0.0;
  w.detector = lit(base.detector, base, level, c);
  if (w.render.lighting || base.has_pictures()) {
    Lighting l = w.render.lighting.value_or(Lighting{});
    l.exposure *= 1.0 - 0.4 * level;
    w.render.lighting = l;
  }
  return w;
}

}  // namespace semvtr
