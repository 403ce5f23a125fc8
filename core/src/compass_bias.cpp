#include "semvtr/core/compass_bias.hpp"

#include <algorithm>
#include <cmath>

#include "semvtr/core/angles.hpp"

namespace semvtr {

void CompassBias::add(const LateralOffset& estimate) {
  if (config_.max_deg <= 0 || !estimate.valid || estimate.heading_error_weight_m2 <= 0) return;
  const double limit = deg_to_rad(config_.max_deg);
  // The estimate saw what is left after the correction applied then: the bias is that plus it.
  const double answer = std::clamp(value() + estimate.heading_error_rad, -limit, limit);
  weight_ += estimate.heading_error_weight_m2;
  sum_ += estimate.heading_error_weight_m2 * answer;
  if (weight_ > config_.memory_weight_m2) {
    const double keep = config_.memory_weight_m2 / weight_;
    weight_ *= keep, sum_ *= keep;
  }
}

double CompassBias::value() const {
  if (config_.max_deg <= 0 || weight_ < config_.min_weight_m2) return 0.0;
  const double limit = deg_to_rad(config_.max_deg);
  return std::clamp(sum_ / weight_, -limit, limit);
}

std::optional<double> CompassBias::correct(std::optional<double> heading_rad) const {
  if (!heading_rad) return heading_rad;
  return std::remainder(*heading_rad - value(), 2 * std::numbers::pi);
}

}  // namespace semvtr
