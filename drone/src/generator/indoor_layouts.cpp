// Rooms, halls and corridors.

#include "detail/random.hpp"
#include "generator/layout.hpp"

namespace semvtr::generator {
namespace {

using detail::uniform;

const std::vector<std::string> kFurniture = {"chair",        "chair",  "chair",        "couch",        "potted plant",
                                             "potted plant", "tv",     "dining table", "refrigerator", "suitcase",
                                             "backpack",     "bench",  "clock",        "vase",         "teddy bear",
                                             "umbrella",     "bicycle"};

bool chance(Rng& rng, double p) { return detail::uniform01(rng) < p; }

Lane furniture_lane(double spacing_min_m, double spacing_max_m) {
  Lane l;
  l.spacing_min_m = spacing_min_m;
  l.spacing_max_m = spacing_max_m;
  l.classes = kFurniture;
  return l;
}

void append(std::vector<Lane>& to, const std::vector<Lane>& more) { to.insert(to.end(), more.begin(), more.end()); }

}  // namespace

// Like the paper's arena: furniture along the walls, often a divider the route turns round (a U),
// else an L through the open room.
Layout room_layout(Rng& rng) {
  Layout out{base_world(rng, false), {}, kFurniture};
  World& w = out.world;
  const double W = uniform(rng, 8, 12), H = uniform(rng, 5, 8);
  w.arena = {{0, 0}, {W, H}, 3.0};
  const double xw = uniform(rng, 1.6, 2.4), xe = W - uniform(rng, 1.6, 2.4);
  const double ys = uniform(rng, 1.3, 1.8), ytop = H - uniform(rng, 1.1, 1.5);
  const Lane along_walls = furniture_lane(0.3, 1.5);
  append(out.lanes, perimeter_lanes(w.arena, along_walls));
  if (chance(rng, 0.7)) {
    const double xd = W / 2 + uniform(rng, -0.5, 0.5), top = ytop - uniform(rng, 0.8, 1.2);
    w.walls.push_back({"divider", {xd, 0}, {xd, top}, 2.5});
    append(out.lanes, wall_lanes(w.walls.back(), along_walls));
    w.teach.path = {{xw, ys}, {xw, ytop}, {xe, ytop}, {xe, uniform(rng, ys, top - 1.0)}};
  } else {
    w.teach.path = {{xw, ys}, {xw, ytop}, {xe, ytop}};
    if (chance(rng, 0.5)) w.teach.path.push_back({xe, uniform(rng, ys, ytop - 2.0)});
  }
  w.repeat.start_radius_m = uniform(rng, 1.0, 2.0);
  return out;
}

// A large room (a lobby, a gym): furniture along the walls and in islands beside the route, an L
// or a U route 2-3.5 m from the walls.
Layout hall_layout(Rng& rng) {
  Layout out{base_world(rng, false), {}, kFurniture};
  World& w = out.world;
  const double W = uniform(rng, 15, 30), H = uniform(rng, 10, std::min(18.0, W));
  w.arena = {{0, 0}, {W, H}, uniform(rng, 4, 6)};
  w.walls = perimeter_walls(w.arena, w.arena.ceiling_m);
  w.teach.corner_radius_m = uniform(rng, 0.5, 0.8);
  const double m = uniform(rng, 2.0, 3.5), ys = uniform(rng, 2.0, 3.0), top = H - m;
  w.teach.path = {{m, ys}, {m, top}, {W - m, top}};
  if (chance(rng, 0.5)) w.teach.path.push_back({W - m, uniform(rng, ys, H / 2)});
  append(out.lanes, perimeter_lanes(w.arena, furniture_lane(0.5, 2.5)));
  // Islands on the inner side of the first two legs, facing the route.
  Lane island = furniture_lane(0.8, 2.5);
  island.gap_m = 0;
  const double in = uniform(rng, 2.0, 3.0);
  out.lanes.push_back(island);
  out.lanes.back().from = {m + in, top - in - 1}, out.lanes.back().to = {m + in, ys};
  out.lanes.push_back(island);
  out.lanes.back().from = {W - m - 1, top - in}, out.lanes.back().to = {m + in + 1, top - in};
  w.repeat.start_radius_m = uniform(rng, 1.5, 3.0);
  return out;
}

// A long narrow corridor flown straight down its middle, the same few classes repeating along
// both sides (doors, benches, plants, screens), sometimes something at its far end.
Layout corridor_layout(Rng& rng) {
  Layout out{base_world(rng, false), {}, {}};
  World& w = out.world;
  const double L = uniform(rng, 20, 40), Wd = uniform(rng, 2, 4);
  w.arena = {{0, 0}, {L, Wd}, uniform(rng, 2.6, 3.0)};
  w.walls = perimeter_walls(w.arena, w.arena.ceiling_m);
  w.teach.altitude_m = std::min(w.teach.altitude_m, 1.5);
  w.repeat.altitudes_m = {w.teach.altitude_m, w.teach.altitude_m + 0.5};
  w.teach.path = {{uniform(rng, 1.5, 2.5), Wd / 2}, {L - uniform(rng, 1.5, 2.5), Wd / 2}};
  const double max_depth = Wd / 2 - w.vehicle.radius_m - 0.3 - 0.1;
  const std::vector<std::string> kinds = {"chair",    "potted plant", "bench",    "tv",   "clock",
                                          "suitcase", "refrigerator", "backpack", "couch"};
  out.mend_classes = shallow_classes(kinds, max_depth);
  Lane side;
  side.classes = pick_classes(rng, out.mend_classes, 2 + detail::uniform_index(rng, 2));
  side.pattern = true;
  side.spacing_min_m = uniform(rng, 1.0, 2.0);
  side.spacing_max_m = side.spacing_min_m + 0.4;
  out.lanes.push_back(side);
  out.lanes.back().from = {0, 0}, out.lanes.back().to = {L, 0};
  out.lanes.push_back(side);
  out.lanes.back().from = {L, Wd}, out.lanes.back().to = {0, Wd};
  if (chance(rng, 0.5)) {
    Lane end = side;
    end.pattern = false;
    end.spacing_min_m = 0.2, end.spacing_max_m = 0.6;
    end.from = {L, 0}, end.to = {L, Wd};
    out.lanes.push_back(end);
  }
  w.repeat.start_radius_m = std::min(uniform(rng, 0.8, 1.5), Wd / 2 - w.vehicle.radius_m - 0.05);
  return out;
}

}  // namespace semvtr::generator
