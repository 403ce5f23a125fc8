#pragma once
// The generator's internals (world_generator.hpp): what a kind draws (the arena, walls, route,
// camera, detector, vehicle, and lanes along which objects stand), the object catalogue, and the
// placement that turns lanes into objects.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "semvtr/drone/world.hpp"
#include "semvtr/drone/world_generator.hpp"

namespace semvtr::generator {

using Rng = std::mt19937_64;

// A line along which objects stand side by side, their backs gap_m off it, extending to its left
// (seen going from -> to) and turned along it.
struct Lane {
  Point2 from, to;
  double gap_m = 0.05;
  double spacing_min_m = 0.5, spacing_max_m = 1.5;  // free space between neighbours
  std::vector<std::string> classes;                 // drawn uniformly, or in turn if pattern
  bool pattern = false;                             // look-alikes in a row: a, b, a, b, ...
};

// A kind's draw before objects are placed: the world without objects, its lanes, and the classes
// an object added to mend a thin stretch is drawn from.
struct Layout {
  World world;
  std::vector<Lane> lanes;
  std::vector<std::string> mend_classes;
};

Layout room_layout(Rng& rng);
Layout hall_layout(Rng& rng);
Layout corridor_layout(Rng& rng);
Layout warehouse_layout(Rng& rng);
Layout outdoor_layout(Rng& rng);
Layout loop_layout(Rng& rng);

// What the kinds share: camera, vehicle and detector drawn within indoor or outdoor ranges (the
// shared worlds' detector sections are the indoor reference), the repeat block, the teach speed.
World base_world(Rng& rng, bool outdoor);
// The four walls of the arena as lanes, counter-clockwise (so their left is inside).
std::vector<Lane> perimeter_lanes(const Arena& arena, const Lane& like);
// Both faces of a wall as lanes.
std::vector<Lane> wall_lanes(const Wall& wall, const Lane& like);
// The arena's boundary as walls of `height_m` (a corridor, a hall: sight stops there).
std::vector<Wall> perimeter_walls(const Arena& arena, double height_m);
// The walls of a rectangle (a block, a building).
std::vector<Wall> box_walls(Point2 min, Point2 max, double height_m, const std::string& id);

// One object of `class_name` with its catalogue size (each dimension x0.85-1.15), base height
// and detectability drawn; placed by the caller.
WorldObject draw_object(Rng& rng, const std::string& class_name);
// The catalogue's nominal depth of a class (metres), to leave out classes too deep for a place.
double nominal_depth_m(const std::string& class_name);
// Of `classes`, those no deeper than max_depth_m.
std::vector<std::string> shallow_classes(const std::vector<std::string>& classes, double max_depth_m);
// n distinct classes of `classes` (fewer if it has fewer), in drawn order.
std::vector<std::string> pick_classes(Rng& rng, std::vector<std::string> classes, std::size_t n);

// Places objects along every lane, keeping only those inside the arena, clear of the path by
// `clearance_m`, of the walls and of each other; ids "<class>-<n>".
void place_lanes(World& world, const std::vector<Lane>& lanes, double clearance_m, Rng& rng);
// Whether `o` may join the world: footprint inside the arena, clear of the path, walls, objects.
bool placeable(const World& world, const WorldObject& o, double clearance_m);
// Mirrors the whole world about the arena's middle in x and / or y (the other way round).
void mirror(World& world, bool in_x, bool in_y);

std::string object_id(const World& world, const std::string& class_name);

}  // namespace semvtr::generator
