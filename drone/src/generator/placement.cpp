// Objects along lanes, and the geometric checks that keep them where the world can hold them.

#include <algorithm>
#include <array>
#include <cmath>

#include "detail/geometry.hpp"
#include "detail/random.hpp"
#include "generator/layout.hpp"
#include "semvtr/core/angles.hpp"
#include "semvtr/drone/teach_path.hpp"

namespace semvtr::generator {
namespace {

constexpr double kObjectGap_m = 0.05;  // between neighbouring footprints
constexpr double kWallStep_m = 0.03;   // walls are checked against footprints this often

// The footprint's corners, its edges' midpoints and its centre.
std::vector<Point2> outline(const WorldObject& o) {
  const double c = std::cos(deg_to_rad(o.yaw_deg)), s = std::sin(deg_to_rad(o.yaw_deg));
  std::vector<Point2> out;
  for (double fx : {-0.5, 0.0, 0.5})
    for (double fy : {-0.5, 0.0, 0.5}) {
      const double x = fx * o.size.x, y = fy * o.size.y;
      out.push_back({o.position.x + c * x - s * y, o.position.y + s * x + c * y});
    }
  return out;
}

bool inside_arena(const Arena& a, const WorldObject& o) {
  const auto pts = outline(o);
  return std::all_of(pts.begin(), pts.end(), [&](const Point2& p) {
    return p.x >= a.min.x && p.x <= a.max.x && p.y >= a.min.y && p.y <= a.max.y;
  });
}

bool apart(const WorldObject& a, const WorldObject& b) {
  const double reach = std::hypot(a.size.x, a.size.y) / 2 + std::hypot(b.size.x, b.size.y) / 2 + kObjectGap_m;
  if (std::hypot(a.position.x - b.position.x, a.position.y - b.position.y) > reach) return true;
  for (const auto& p : outline(a))
    if (detail::distance_to_footprint(p, b) < kObjectGap_m) return false;
  for (const auto& p : outline(b))
    if (detail::distance_to_footprint(p, a) < kObjectGap_m) return false;
  return true;
}

bool clear_of_wall(const Wall& w, const WorldObject& o) {
  const double len = std::hypot(w.to.x - w.from.x, w.to.y - w.from.y);
  const int n = std::max(1, static_cast<int>(len / kWallStep_m));
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    const Point2 p{w.from.x + t * (w.to.x - w.from.x), w.from.y + t * (w.to.y - w.from.y)};
    if (detail::distance_to_footprint(p, o) < 0.02) return false;
  }
  return true;
}

bool clear_of_path(const World& world, const WorldObject& o, double clearance_m) {
  const TeachPath path(world.teach);
  for (const auto& p : path.sample(0.05))
    if (detail::distance_to_footprint({p.x, p.y}, o) < clearance_m) return false;
  return true;
}

Lane with_line(const Lane& like, Point2 from, Point2 to) {
  Lane l = like;
  l.from = from;
  l.to = to;
  return l;
}

}  // namespace

std::string object_id(const World& world, const std::string& class_name) {
  std::string base = class_name;
  std::replace(base.begin(), base.end(), ' ', '-');
  return base + "-" + std::to_string(world.objects.size());
}

bool placeable(const World& world, const WorldObject& o, double clearance_m) {
  if (!inside_arena(world.arena, o)) return false;
  for (const auto& w : world.walls)
    if (!clear_of_wall(w, o)) return false;
  for (const auto& other : world.objects)
    if (!apart(o, other)) return false;
  return clear_of_path(world, o, clearance_m);
}

void place_lanes(World& world, const std::vector<Lane>& lanes, double clearance_m, Rng& rng) {
  for (const auto& lane : lanes) {
    if (lane.classes.empty()) continue;
    const double dx = lane.to.x - lane.from.x, dy = lane.to.y - lane.from.y;
    const double len = std::hypot(dx, dy);
    if (len <= 0) continue;
    const double ux = dx / len, uy = dy / len;  // along; its left is (-uy, ux)
    double t = detail::uniform(rng, 0.0, lane.spacing_max_m);
    for (std::size_t k = 0;; ++k) {
      const auto& name = lane.pattern ? lane.classes[k % lane.classes.size()]
                                      : lane.classes[detail::uniform_index(rng, lane.classes.size())];
      WorldObject o = draw_object(rng, name);
      if (t + o.size.x > len) break;
      const double along = t + o.size.x / 2, out = lane.gap_m + o.size.y / 2;
      o.position.x = lane.from.x + ux * along - uy * out;
      o.position.y = lane.from.y + uy * along + ux * out;
      o.yaw_deg = rad_to_deg(std::atan2(uy, ux));
      o.id = object_id(world, name);
      if (placeable(world, o, clearance_m)) world.objects.push_back(o);
      t += o.size.x + detail::uniform(rng, lane.spacing_min_m, lane.spacing_max_m);
    }
  }
}

std::vector<Lane> perimeter_lanes(const Arena& a, const Lane& like) {
  const Point2 sw = a.min, se{a.max.x, a.min.y}, ne = a.max, nw{a.min.x, a.max.y};
  return {with_line(like, sw, se), with_line(like, se, ne), with_line(like, ne, nw), with_line(like, nw, sw)};
}

std::vector<Lane> wall_lanes(const Wall& wall, const Lane& like) {
  return {with_line(like, wall.from, wall.to), with_line(like, wall.to, wall.from)};
}

std::vector<Wall> box_walls(Point2 min, Point2 max, double height_m, const std::string& id) {
  const Point2 se{max.x, min.y}, nw{min.x, max.y};
  return {{id + "-s", min, se, height_m},
          {id + "-e", se, max, height_m},
          {id + "-n", max, nw, height_m},
          {id + "-w", nw, min, height_m}};
}

std::vector<Wall> perimeter_walls(const Arena& a, double height_m) { return box_walls(a.min, a.max, height_m, "wall"); }

void mirror(World& world, bool in_x, bool in_y) {
  const Arena& a = world.arena;
  const auto flip = [&](Point2 p) {
    if (in_x) p.x = a.min.x + a.max.x - p.x;
    if (in_y) p.y = a.min.y + a.max.y - p.y;
    return p;
  };
  for (auto& w : world.walls) w.from = flip(w.from), w.to = flip(w.to);
  for (auto& p : world.teach.path) p = flip(p);
  for (auto& o : world.objects) {
    const Point2 q = flip({o.position.x, o.position.y});
    o.position.x = q.x, o.position.y = q.y;
    if (in_x) o.yaw_deg = 180 - o.yaw_deg;
    if (in_y) o.yaw_deg = -o.yaw_deg;
    o.yaw_deg = std::fmod(o.yaw_deg + 720, 360);
  }
}

}  // namespace semvtr::generator
