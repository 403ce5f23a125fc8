#pragma once
// How far the vehicle has come along its own path, from its own estimates only: metres flown
// (its velocity, integrated) plus `turn_m_per_rad` per radian turned (its heading), so that a
// turn in place advances the reading as the keyframes taught through it advance the route.
// The teach stores the reading in each keyframe; the repeat reads its own the same way, and the
// difference says how many keyframes the vehicle has passed, whatever the scenes look like.

#include <optional>
#include <vector>

#include "semvtr/core/types.hpp"

namespace semvtr {

class Odometer {
 public:
  explicit Odometer(double turn_m_per_rad) : turn_m_per_rad_(turn_m_per_rad) {}
  // Advances to frame time t_s. Steps longer than max_step_s (a stalled feed) count as max_step_s.
  void advance(double t_s, const VehicleState& vehicle);
  // Metres along the path since the first frame with a velocity; empty before it.
  std::optional<double> path_m() const { return path_m_; }

  static constexpr double max_step_s = 0.5;

 private:
  double turn_m_per_rad_;
  std::optional<double> path_m_, last_t_s_, last_heading_rad_;
};

// Each keyframe's translation along the teach from the first: its odometer readings' steps less
// their turn credit (turn_m_per_rad per radian between neighbours' headings, where both are known),
// never negative; empty when a keyframe has no reading.
std::vector<double> taught_translation(const Route& route, double turn_m_per_rad);

}  // namespace semvtr
