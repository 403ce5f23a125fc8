#pragma once
// A place changing day by day: a series of variants of one world for the multi-experience
// repeat experiment (`semvtr experiment --days`). Day 0 is the world as given; each later day
// moves some objects a little further, removes a few more, and lights the place differently.
//
// The drift, all drawn from one seed so that a day is the same whenever it is asked for:
// - moves: a random move_share of the objects each drift along their own random direction,
//   step_m a day, from a random day on; an object stops where the next step would bring it
//   within min_clearance_m of the teach path (or out of the arena): the drone must not hit it;
// - removals: a random remove_share of the objects go, one after another, spread evenly over
//   the days (the last on day `days`);
// - lights: each day a level in [0, 1] drawn uniformly (day 0: 0): the detector model is
//   interpolated from the world's own (0) to its dark version (1): recall x 0.87, box noise
//   x 1.25, confidence mean - 0.08 and sigma + 0.02, and objects smaller than small_object_m
//   detected 0.4 as often (the spotlight world's pattern), the picture's exposure 1 -> 0.6.

#include <cstdint>

#include "semvtr/drone/world.hpp"

namespace semvtr {

struct DriftConfig {
  int days = 10;                 // the day by which the removals are complete
  double move_share = 0.5;       // of the objects, drifting
  double step_m = 0.08;          // each mover's drift a day, metres
  double remove_share = 0.3;     // of the objects, gone by the last day
  double min_clearance_m = 0.6;  // from the teach path to a moved object's footprint, metres
  double small_object_m = 0.35;  // largest size of an object the dark detector mostly misses
  bool lights = true;            // vary the lighting; false: day 0's all along
};

// The world on `day` (0..days; later days keep the last day's removals and go on drifting),
// named "<name>-day-<day>". Throws std::invalid_argument for a negative day.
World drift_world(const World& base, int day, std::uint64_t seed, const DriftConfig& config = {});
// The lighting level of `day` (0 as taught, 1 the darkest), as drift_world uses it.
double drift_light_level(int day, std::uint64_t seed);

}  // namespace semvtr
