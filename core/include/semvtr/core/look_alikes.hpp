#pragma once
// Where a taught route saw look-alikes: two or more objects of one class in one keyframe. Near
// such a place a class seen once in the view may be either of them (a network misses one of two
// look-alike pictures for a dozen keyframes at a time), so one object of it cannot say alone how
// far the camera stands beside the path (lateral_offset.hpp, trust_lone_object). Known from the
// route itself: computed once per route.

#include <vector>

#include "semvtr/core/types.hpp"

namespace semvtr {

struct LookAlikeConfig {
  // A keyframe is near another within this many metres of taught path (their odometer readings,
  // odometer.hpp); 1 m covers the end of a route taught slowing down towards two look-alikes.
  double reach_m = 1.0;
  // ... or, where either keyframe lacks a reading, within this many keyframes (about 0.18 s each)
  int reach_keyframes = 20;
};

// Per keyframe of the route, the classes (COCO ids, ascending) of which some keyframe near it
// holds two or more objects; empty where none does.
std::vector<std::vector<int>> look_alike_classes(const Route& route, const LookAlikeConfig& config = {});
// The same over any keyframes in route order (an experience's own, say).
std::vector<std::vector<int>> look_alike_classes(const std::vector<Keyframe>& keyframes,
                                                 const LookAlikeConfig& config = {});

}  // namespace semvtr
