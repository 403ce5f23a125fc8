#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "semvtr/core/angles.hpp"
#include "semvtr/core/compass_bias.hpp"

using namespace semvtr;

namespace {

// A lateral estimate that saw the heading `total_rad` off before `bias` was taken off it.
LateralOffset saw(const CompassBias& bias, double total_rad, double weight_m2) {
  LateralOffset e;
  e.valid = true;
  e.heading_error_rad = total_rad - bias.value();
  e.heading_error_weight_m2 = weight_m2;
  return e;
}

}  // namespace

TEST_CASE("the compass bias is applied once enough depth spread has been seen", "[compass]") {
  CompassBias bias(CompassBiasConfig{.max_deg = 10, .min_weight_m2 = 40, .memory_weight_m2 = 2000});
  for (int i = 0; i < 3; ++i) bias.add(saw(bias, 0.05, 10));
  CHECK(bias.value() == 0.0);  // 30 m^2 seen
  bias.add(saw(bias, 0.05, 10));
  CHECK(bias.value() == Approx(0.05));
}

TEST_CASE("an estimate made with the bias taken off adds what is left to it", "[compass]") {
  CompassBias bias(CompassBiasConfig{.max_deg = 10, .min_weight_m2 = 40, .memory_weight_m2 = 2000});
  bias.add(saw(bias, 0.05, 40));
  LateralOffset left;  // what a view showed with 0.05 taken off: 0.01 rad too far the other way
  left.valid = true, left.heading_error_rad = -0.01, left.heading_error_weight_m2 = 40;
  bias.add(left);
  CHECK(bias.value() == Approx((0.05 + 0.04) / 2));
}

TEST_CASE("invalid estimates and estimates with no depth spread teach nothing", "[compass]") {
  CompassBias bias(CompassBiasConfig{.max_deg = 10, .min_weight_m2 = 1, .memory_weight_m2 = 2000});
  LateralOffset invalid = saw(bias, 0.05, 40);
  invalid.valid = false;
  bias.add(invalid);
  bias.add(saw(bias, 0.05, 0));
  CHECK(bias.value() == 0.0);
}

TEST_CASE("the compass bias is clamped to its limit and off at a limit of 0", "[compass]") {
  CompassBias bias(CompassBiasConfig{.max_deg = 10, .min_weight_m2 = 1, .memory_weight_m2 = 2000});
  bias.add(saw(bias, 0.5, 40));
  CHECK(bias.value() == Approx(deg_to_rad(10)));
  CompassBias off(CompassBiasConfig{.max_deg = 0, .min_weight_m2 = 1, .memory_weight_m2 = 2000});
  off.add(saw(off, 0.05, 40));
  CHECK(off.value() == 0.0);
  CHECK(off.correct(1.0) == 1.0);
}

TEST_CASE("older compass evidence fades beyond the memory", "[compass]") {
  CompassBias bias(CompassBiasConfig{.max_deg = 10, .min_weight_m2 = 1, .memory_weight_m2 = 100});
  bias.add(saw(bias, 0.1, 100));
  bias.add(saw(bias, 0.0, 100));
  CHECK(bias.value() == Approx(0.05));  // 200 m^2 scaled to 100: the two halves alike
  bias.add(saw(bias, 0.0, 100));
  CHECK(bias.value() == Approx(0.025));  // without the memory: 0.1 / 3
}

TEST_CASE("the corrected heading is the reported one less the bias, wrapped", "[compass]") {
  CompassBias bias(CompassBiasConfig{.max_deg = 10, .min_weight_m2 = 1, .memory_weight_m2 = 2000});
  CHECK_FALSE(bias.correct(std::nullopt).has_value());
  bias.add(saw(bias, 0.05, 40));
  CHECK(*bias.correct(1.0) == Approx(0.95));
  CHECK(*bias.correct(-std::numbers::pi + 0.01) == Approx(std::numbers::pi - 0.04));
}
