#include "semvtr/drone/repeat_start.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

#include "detail/geometry.hpp"
#include "detail/random.hpp"
#include "semvtr/drone/teach_path.hpp"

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

namespace {

// Clear places reachable by flight from the first waypoint, on a grid (flood fill): a start
// inside a walled-in block is clear of every wall and still can never reach the route.
class Reachable {
 public:
  static constexpr double kCell_m = 0.1;
  explicit Reachable(const World& world) : world_(world), a_(world.arena) {
    nx_ = static_cast<int>(std::ceil((a_.max.x - a_.min.x) / kCell_m));
    ny_ = static_cast<int>(std::ceil((a_.max.y - a_.min.y) / kCell_m));
    seen_.assign(static_cast<std::size_t>(nx_ * ny_), 0);
    const Point2& s = world.teach.path.front();
    std::vector<int> todo;
    if (const int c = cell(s); c >= 0) seen_[static_cast<std::size_t>(c)] = 1, todo.push_back(c);
    while (!todo.empty()) {
      const int c = todo.back();
      todo.pop_back();
      const int x = c % nx_, y = c / nx_;
      for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int X = x + dx, Y = y + dy;
        if (X < 0 || Y < 0 || X >= nx_ || Y >= ny_) continue;
        const int n = Y * nx_ + X;
        if (seen_[static_cast<std::size_t>(n)] || !clear_of_obstacles(world_, centre(X, Y))) continue;
        seen_[static_cast<std::size_t>(n)] = 1;
        todo.push_back(n);
      }
    }
  }
  bool operator()(const Point2& p) const {
    const int c = cell(p);
    return c >= 0 && seen_[static_cast<std::size_t>(c)];
  }

 private:
  int cell(const Point2& p) const {
    const int x = static_cast<int>((p.x - a_.min.x) / kCell_m), y = static_cast<int>((p.y - a_.min.y) / kCell_m);
    return (x < 0 || y < 0 || x >= nx_ || y >= ny_) ? -1 : y * nx_ + x;
  }
  Point2 centre(int x, int y) const { return {a_.min.x + (x + 0.5) * kCell_m, a_.min.y + (y + 0.5) * kCell_m}; }

  const World& world_;
  const Arena& a_;
  int nx_ = 0, ny_ = 0;
  std::vector<char> seen_;
};

}  // namespace

Pose sample_repeat_start(const World& world, std::mt19937_64& rng) {
  constexpr int kTries = 10000;
  constexpr double kPi = std::numbers::pi;
  const auto& path = world.teach.path;
  const auto& rep = world.repeat;
  if (path.empty() || rep.altitudes_m.empty())
    throw std::invalid_argument(world.source + ": repeat starts need teach.path and repeat.altitudes_m");
  const Reachable reachable(world);
  const double along = teach_start_pose(world.teach).yaw;
  for (int i = 0; i < kTries; ++i) {
    const double radius = rep.start_radius_m * std::sqrt(detail::uniform01(rng));  // uniform in area
    const double angle = detail::uniform(rng, -kPi, kPi);
    const Point2 p{path[0].x + radius * std::cos(angle), path[0].y + radius * std::sin(angle)};
    if (!clear_of_obstacles(world, p) || !reachable(p)) continue;
    const double z = rep.altitudes_m[detail::uniform_index(rng, rep.altitudes_m.size())];
    const double yaw = rep.random_heading ? detail::uniform(rng, -kPi, kPi) : along;
    return {p.x, p.y, z, yaw};
  }
  throw std::runtime_error(world.source + ": found no clear repeat start within repeat.start_radius_m");
}

}  // namespace semvtr
