#pragma once
// Where a repeat trial starts (a world's `repeat` block, world-format.md).

#include <random>

#include "semvtr/core/types.hpp"
#include "semvtr/drone/world.hpp"

namespace semvtr {

// A start pose: uniform in the disc of repeat.start_radius_m around the first teach waypoint,
// inside the arena and clear of walls and objects' footprints by vehicle.radius_m (the arena's
// edge too), at one of repeat.altitudes_m, heading uniform in [-pi, pi) if repeat.random_heading
// else along the first teach segment; and reachable by flight from the first waypoint (a flood
// fill of clear places on a 0.1 m grid), so never inside a walled-in block. Draws from `rng` only (pass
// Simulator::random() to keep one generator per trial). Throws std::invalid_argument without a teach path or altitudes,
// and std::runtime_error when no such place is found (the disc is blocked).
Pose sample_repeat_start(const World& world, std::mt19937_64& rng);

// True when a vehicle of the world's radius at p touches no wall or object and is inside the arena
// with that margin.
bool clear_of_obstacles(const World& world, const Point2& p);

}  // namespace semvtr
