#include <catch2/catch.hpp>

#include <numbers>

#include "keyframes.hpp"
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

TEST_CASE("the teach's translation is its odometer steps less the turn credit between keyframes", "[odometer]") {
  // 1 m straight, then 1 m more with a quarter turn credited 0.5 m/rad (0.785 m), then a turn in
  // place credited more than its step (clamped at 0), then a keyframe with no heading (no credit).
  Route route;
  const double half_pi = std::numbers::pi / 2;
  const double odometer[] = {0.0, 1.0, 2.0 + 0.5 * half_pi, 2.5 + 0.5 * half_pi, 3.0 + 0.5 * half_pi};
  const std::optional<double> heading[] = {0.0, 0.0, half_pi, 2 * half_pi, std::nullopt};
  for (int i = 0; i < 5; ++i) {
    route.keyframes.push_back(test::keyframe({}, i * 0.2, heading[i]));
    route.keyframes.back().odometer_m = odometer[i];
  }
  const auto t = taught_translation(route, 0.5);
  REQUIRE(t.size() == 5);
  CHECK(t[0] == 0.0);
  CHECK(t[1] == Approx(1.0));
  CHECK(t[2] == Approx(2.0));
  CHECK(t[3] == Approx(2.0));  // 0.5 m flown against 0.785 m of turn credit: nothing
  CHECK(t[4] == Approx(2.5));
  route.keyframes[3].odometer_m.reset();
  CHECK(taught_translation(route, 0.5).empty());
}
