#include "semvtr/drone/repeat_start.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "detail/geometry.hpp"
#include "detail/random.hpp"

namespace semvtr {

bool clear_of_obstacles(const World& world, const Point2& p) {
  const double r = world.vehicle.radius_m;
  const auto& a = world.arena;
  if (p.x < a.min.x + r || p.x > a.max.x - r || p.y < a.min.y + r || p.y > a.max.y - r) return false;
  for (const auto& w : world.walls)
    if (detail::distance_to_segment(p, w.from, w.to) < r) return false;
  for (const auto& o : world.objects)
    if (detail::distance_to_footprint(p, o) < r) return false;
  return true;
}

Pose sample_repeat_start(const World& world, std::mt19937_64& rng) {
  constexpr int kTries = 10000;
  constexpr double kPi = std::numbers::pi;
  const auto& path = world.teach.path;
  const auto& rep = world.repeat;
  if (path.empty() || rep.altitudes_m.empty())
    throw std::invalid_argument(world.source + ": repeat starts need teach.path and repeat.altitudes_m");
  const double along = path.size() > 1 ? std::atan2(path[1].y - path[0].y, path[1].x - path[0].x) : 0.0;
  for (int i = 0; i < kTries; ++i) {
    const double radius = rep.start_radius_m * std::sqrt(detail::uniform01(rng));  // uniform in area
    const double angle = detail::uniform(rng, -kPi, kPi);
    const Point2 p{path[0].x + radius * std::cos(angle), path[0].y + radius * std::sin(angle)};
    if (!clear_of_obstacles(world, p)) continue;
    const double z = rep.altitudes_m[detail::uniform_index(rng, rep.altitudes_m.size())];
    const double yaw = rep.random_heading ? detail::uniform(rng, -kPi, kPi) : along;
    return {p.x, p.y, z, yaw};
  }
  throw std::runtime_error(world.source + ": found no clear repeat start within repeat.start_radius_m");
}

}  // namespace semvtr
