#include <catch2/catch.hpp>

#include <numbers>

#include "semvtr/core/odometer.hpp"

using namespace semvtr;

namespace {

VehicleState moving(double vx, double vy, std::optional<double> heading_rad = {}) {
  VehicleState v;
  v.v_world = WorldVelocity{vx, vy};
  v.heading_rad = heading_rad;
  return v;
}

}  // namespace

TEST_CASE("the odometer integrates the speed the vehicle reports", "[odometer]") {
  Odometer odo(0.5);
  CHECK_FALSE(odo.path_m().has_value());
  for (int f = 0; f <= 20; ++f) odo.advance(f * 0.1, moving(0.3, -0.4));  // 0.5 m/s for 2 s
  REQUIRE(odo.path_m().has_value());
  CHECK(*odo.path_m() == Approx(1.0).margin(1e-12));
}

TEST_CASE("a turn in place advances the odometer by its metres per radian", "[odometer]") {
  Odometer odo(0.5);
  for (int f = 0; f <= 10; ++f) odo.advance(f * 0.1, moving(0, 0, std::numbers::pi / 2 * f / 10));
  CHECK(*odo.path_m() == Approx(0.5 * std::numbers::pi / 2).margin(1e-12));
  // Across the +-pi seam a turn of 0.2 rad counts as 0.2 rad, not 2 pi - 0.2.
  Odometer seam(1.0);
  seam.advance(0, moving(0, 0, std::numbers::pi - 0.1));
  seam.advance(0.1, moving(0, 0, -std::numbers::pi + 0.1));
  CHECK(*seam.path_m() == Approx(0.2).margin(1e-12));
}

TEST_CASE("a stalled feed counts at most half a second of flight", "[odometer]") {
  Odometer odo(0.0);
  odo.advance(0, moving(1, 0));
  odo.advance(3, moving(1, 0));  // 3 s without a frame
  CHECK(*odo.path_m() == Approx(Odometer::max_step_s).margin(1e-12));
}

TEST_CASE("frames without a velocity add nothing and the reading waits for the first", "[odometer]") {
  Odometer odo(0.5);
  odo.advance(0, VehicleState{});
  odo.advance(0.1, VehicleState{});
  CHECK_FALSE(odo.path_m().has_value());
  odo.advance(0.2, moving(1, 0));
  odo.advance(0.3, VehicleState{});  // a lost estimate: the reading holds
  odo.advance(0.4, moving(1, 0));
  CHECK(*odo.path_m() == Approx(0.1).margin(1e-12));
}
