// Warehouses, outdoor parks and loops.

#include <cmath>

#include "detail/random.hpp"
#include "generator/layout.hpp"

namespace semvtr::generator {
namespace {

using detail::uniform;

bool chance(Rng& rng, double p) { return detail::uniform01(rng) < p; }

const std::vector<std::string> kStock = {"suitcase", "refrigerator", "bench", "chair",       "bicycle",
                                         "tv",       "backpack",     "couch", "potted plant"};
const std::vector<std::string> kStreet = {"bench",         "bench",        "fire hydrant", "stop sign",
                                          "parking meter", "bicycle",      "potted plant", "traffic light",
                                          "umbrella",      "dining table", "chair"};
const std::vector<std::string> kFurniture = {
    "chair",    "chair",    "couch", "potted plant", "potted plant", "tv",         "dining table", "refrigerator",
    "suitcase", "backpack", "bench", "clock",        "vase",         "teddy bear", "umbrella",     "bicycle"};

// Lanes both sides of the leg a -> b, `offset_m` off it, reaching `extend_m` past its ends.
std::vector<Lane> side_lanes(Point2 a, Point2 b, double offset_m, double extend_m, const Lane& like) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const double ux = (b.x - a.x) / len, uy = (b.y - a.y) / len, nx = -uy, ny = ux;
  const Point2 a2{a.x - ux * extend_m, a.y - uy * extend_m}, b2{b.x + ux * extend_m, b.y + uy * extend_m};
  Lane left = like, right = like;
  left.from = {a2.x + nx * offset_m, a2.y + ny * offset_m}, left.to = {b2.x + nx * offset_m, b2.y + ny * offset_m};
  right.from = {b2.x - nx * offset_m, b2.y - ny * offset_m}, right.to = {a2.x - nx * offset_m, a2.y - ny * offset_m};
  return {left, right};
}

void append(std::vector<Lane>& to, const std::vector<Lane>& more) { to.insert(to.end(), more.begin(), more.end()); }

}  // namespace

// Racks (opaque, taller than the drone) in rows with aisles between them, stocked with the same
// two or three classes; the route snakes up one aisle and down the next (two or three aisles).
Layout warehouse_layout(Rng& rng) {
  Layout out{base_world(rng, false), {}, {}};
  World& w = out.world;
  const int aisles = chance(rng, 0.5) ? 2 : 3;
  const double S = uniform(rng, 3.4, 4.4), x0 = uniform(rng, 2.5, 4.0), yc = uniform(rng, 2.8, 3.8);
  const double H = uniform(rng, 14, 24), W = x0 + aisles * S + uniform(rng, 2.5, 4.0);
  w.arena = {{0, 0}, {W, H}, uniform(rng, 6, 8)};
  w.walls = perimeter_walls(w.arena, w.arena.ceiling_m);
  Lane stock;
  stock.classes = pick_classes(rng, kStock, 2 + detail::uniform_index(rng, 2));
  stock.gap_m = 0.02;
  stock.spacing_min_m = 0.2, stock.spacing_max_m = 1.0;
  out.mend_classes = stock.classes;
  const double rack_h = uniform(rng, 3.0, 4.5);
  for (int i = 0; i <= aisles; ++i) {
    const double x = x0 + i * S;
    w.walls.push_back({"rack-" + std::to_string(i), {x, yc}, {x, H - yc}, rack_h});
    append(out.lanes, wall_lanes(w.walls.back(), stock));
  }
  Lane ends = stock;
  ends.spacing_min_m = 1.0, ends.spacing_max_m = 3.0;
  ends.gap_m = 0.05;
  const auto perimeter = perimeter_lanes(w.arena, ends);
  out.lanes.push_back(perimeter[0]), out.lanes.push_back(perimeter[2]);  // the south and north walls
  const double yn = H - yc + uniform(rng, 0.9, 1.4), ys = yc - uniform(rng, 0.9, 1.4);
  const auto aisle = [&](int i) { return x0 + (i + 0.5) * S; };
  w.teach.path = {{aisle(0), yc - uniform(rng, 0.3, 0.8)}, {aisle(0), yn}, {aisle(1), yn}};
  if (aisles == 2) {
    w.teach.path.push_back({aisle(1), uniform(rng, yc + 1.5, H / 2)});
  } else {
    w.teach.path.push_back({aisle(1), ys});
    w.teach.path.push_back({aisle(2), ys});
    w.teach.path.push_back({aisle(2), uniform(rng, H / 2, H - yc - 1.5)});
  }
  w.teach.corner_radius_m = 0.5;
  w.repeat.start_radius_m = uniform(rng, 1.0, 2.0);
  return out;
}

// A park or a street block: sparse street furniture beside an L or U route along its paths,
// parked cars along some legs; flown higher, seen by a harder detector.
Layout outdoor_layout(Rng& rng) {
  Layout out{base_world(rng, true), {}, kStreet};
  World& w = out.world;
  const double W = uniform(rng, 30, 60), H = uniform(rng, 20, std::min(40.0, W));
  w.arena = {{0, 0}, {W, H}, uniform(rng, 8, 12)};
  const double m = uniform(rng, 4, 8);
  w.teach.path = {{m, uniform(rng, m, m + 3)}, {m, H - m}, {W - m, H - m}};
  if (chance(rng, 0.5)) w.teach.path.push_back({W - m, uniform(rng, m + 3, H / 2)});
  Lane street;
  street.classes = kStreet;
  street.spacing_min_m = 3, street.spacing_max_m = 8;
  Lane parking;
  parking.classes = {"car", "car", "car", "bicycle", "motorcycle", "truck"};
  parking.spacing_min_m = 2, parking.spacing_max_m = 10;
  for (std::size_t i = 0; i + 1 < w.teach.path.size(); ++i) {
    const Point2 a = w.teach.path[i], b = w.teach.path[i + 1];
    append(out.lanes, side_lanes(a, b, uniform(rng, 1.5, 3.5), uniform(rng, 2, 5), street));
    if (chance(rng, 0.5)) out.lanes.push_back(side_lanes(a, b, uniform(rng, 3.5, 5.0), 0, parking)[chance(rng, 0.5)]);
  }
  w.repeat.start_radius_m = uniform(rng, 2.0, 4.0);
  return out;
}

// An office floor round a central block, the route once round and on along a stretch it passed
// (like office-loop): the end's place is also passed on the first lap.
Layout loop_layout(Rng& rng) {
  Layout out{base_world(rng, false), {}, kFurniture};
  World& w = out.world;
  const double W = uniform(rng, 11, 16), H = uniform(rng, 7, 10);
  w.arena = {{0, 0}, {W, H}, 3.0};
  const double p = uniform(rng, 1.1, 1.5), b = p + uniform(rng, 1.2, 1.6);
  w.walls = box_walls({b, b}, {W - b, H - b}, 2.5, "block");
  const Point2 c1{W - p, p}, c2{W - p, H - p}, c3{p, H - p}, c0{p, p};
  const Point2 start{uniform(rng, 0.3, 0.6) * W, p};
  const double t = uniform(rng, 0.3, 0.7);
  w.teach.path = {start, c1, c2, c3, c0, c1, {c1.x, c1.y + t * (c2.y - c1.y)}};
  Lane furniture;
  furniture.classes = kFurniture;
  furniture.spacing_min_m = 0.8, furniture.spacing_max_m = 2.5;
  append(out.lanes, perimeter_lanes(w.arena, furniture));
  for (const auto& wall : w.walls) {
    out.lanes.push_back(furniture);  // the block's outer faces: the left of each wall reversed
    out.lanes.back().from = wall.to, out.lanes.back().to = wall.from;
  }
  w.repeat.start_radius_m = uniform(rng, 1.0, 2.0);
  return out;
}

}  // namespace semvtr::generator
