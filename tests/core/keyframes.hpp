#pragma once
// Keyframes for tests, from the fields a test cares about (the rest unknown, as when a vehicle
// reports nothing of them).

#include <optional>
#include <utility>

#include "semvtr/core/types.hpp"

namespace semvtr::test {

inline Keyframe keyframe(Scene scene, double t_s, std::optional<double> heading_rad = {}) {
  Keyframe k;
  k.scene = std::move(scene);
  k.timestamp_s = t_s;
  k.heading_rad = heading_rad;
  return k;
}

}  // namespace semvtr::test
