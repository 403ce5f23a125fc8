#pragma once
// How far the repeat's compass disagrees with the teach's. Two flights' AHRS headings differ by a
// few degrees (the magnetometer indoors), and a heading change off by e moves every lateral
// answer by about e times the object's depth: 3 degrees with objects 8 m away reads a drone
// 0.4 m beside the path as on it, and the drone holds there. Each lateral estimate says how far
// off the heading it was given was (its answers against their levers, lateral_offset.hpp); the
// weighted mean of those over the flight is the bias, taken off the vehicle's heading.

#include <optional>

#include "semvtr/core/lateral_offset.hpp"

namespace semvtr {

struct CompassBiasConfig {
  double max_deg = 10.0;             // bias and single answers clamped to this (0: off)
  double min_weight_m2 = 40.0;       // lever spread seen before the bias is applied
  double memory_weight_m2 = 2000.0;  // older evidence fades beyond this much spread
};

class CompassBias {
 public:
  using Config = CompassBiasConfig;  // mission.compass_bias_* in JSON
  explicit CompassBias(Config config) : config_(config) {}

  // Learns from a lateral estimate made with the heading corrected by value() at the time.
  void add(const LateralOffset& estimate);
  // Radians to subtract from the vehicle's heading (counter-clockwise positive); 0 until enough
  // evidence is seen, or when off.
  double value() const;
  // The vehicle's heading with the bias taken off.
  std::optional<double> correct(std::optional<double> heading_rad) const;

 private:
  Config config_;
  double weight_ = 0, sum_ = 0;  // sum of weight * (bias then + the estimate's heading error)
};

}  // namespace semvtr
