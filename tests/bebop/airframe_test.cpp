// PCMD as the Bebop 2 reads it (percent of MaxTilt, of MaxRotationSpeed, of MaxVerticalSpeed) and
// the tilt -> speed model the fake flies and the driver's mapping inverts. Defaults: drag 0.35/s,
// MaxTilt 10 deg, MaxVerticalSpeed 1 m/s, MaxRotationSpeed 90 deg/s, a command of 1.0 = 1 m/s.
#include <catch2/catch.hpp>

#include <cmath>

#include "semvtr/core/angles.hpp"
#include "semvtr/drone/bebop/airframe.hpp"

using namespace semvtr;
using namespace semvtr::bebop;

TEST_CASE("a velocity command becomes the tilt whose terminal speed it asks for", "[bebop][airframe]") {
  // forward 0.5 = 0.5 m/s: atan(0.5 * 0.35 / 9.81) = 1.022 deg = 10.2 % of 10 deg -> pitch +10;
  // left 0.25 = 0.25 m/s: 0.511 deg = 5.1 % -> roll -5 (right positive); ccw 0.2 -> yaw -20;
  // up 0.1 = 0.1 m/s of 1 m/s -> gaz +10.
  CHECK(to_pcmd({0.5, 0.25, 0.1, 0.2}) == Pcmd{1, -5, 10, -20, 10, 0});
  CHECK(to_pcmd({1.0, 0, 0, 0}).pitch == 20);     // atan(0.35 / 9.81) = 2.043 deg
  CHECK(to_pcmd({0, 0, 0, 0.3}).flag == 0);       // pure yaw leaves roll/pitch off
  CHECK(to_pcmd({100.0, 0, 0, 0}).pitch == 100);  // clamped at MaxTilt
  // Half the tilt limit asks for twice the speed: 1 m/s at MaxTilt 5 deg is 41 %.
  PcmdScale five;
  five.limits.max_tilt_deg = 5;
  CHECK(to_pcmd({1.0, 0, 0, 0}, five).pitch == 41);
  // A climb of 1 m/s with MaxVerticalSpeed 2 m/s is gaz 50.
  PcmdScale climb;
  climb.limits.max_vertical_speed_mps = 2;
  CHECK(to_pcmd({0, 0, 1.0, 0}, climb).gaz == 50);
}

TEST_CASE("a PCMD maps back onto the speed its tilt reaches", "[bebop][airframe]") {
  // pitch 20 % of 10 deg = 2 deg: 9.81 tan(2 deg) / 0.35 = 0.979 m/s, 0.979 of 1 m/s.
  const VelocityCommand c = to_velocity(Pcmd{1, -20, 20, 50, -30, 0});
  CHECK(c.forward == Approx(0.9788).epsilon(1e-3));
  CHECK(c.lateral == Approx(0.9788).epsilon(1e-3));
  CHECK(c.yaw_rate == Approx(-0.5));
  CHECK(c.vertical == Approx(-0.3));
  CHECK(to_velocity(Pcmd{0, 0, 20, 0, 0, 0}).forward == 0);  // flag 0 ignores roll and pitch
}

TEST_CASE("a constant tilt accelerates the airframe against drag to its terminal speed", "[bebop][airframe]") {
  // pitch 50 % of 10 deg = 5 deg: terminal 9.81 tan(5 deg) / 0.35 = 2.452 m/s, time constant
  // 1 / 0.35 = 2.857 s; after one time constant 2.452 (1 - 1/e) = 1.550 m/s.
  Airframe a;
  const Pcmd pitch{1, 0, 50, 0, 0, 0};
  const double tau = 1 / 0.35;
  for (int i = 0; i < 100; ++i) a.step(pitch, {}, tau / 100);
  CHECK(a.velocity().forward_mps == Approx(1.5501).epsilon(1e-3));
  CHECK(a.velocity().left_mps == 0);
  for (int i = 0; i < 1000; ++i) a.step(pitch, {}, 0.02);  // 20 s more: 7 time constants
  CHECK(a.velocity().forward_mps == Approx(2.4522).epsilon(2e-3));
  CHECK(terminal_speed_mps(5) == Approx(2.4522).epsilon(1e-4));
  // Roll right at 50 %: the same speed to the right (negative left).
  Airframe b;
  for (int i = 0; i < 1000; ++i) b.step({1, 50, 0, 0, 0, 0}, {}, 0.02);
  CHECK(b.velocity().left_mps == Approx(-2.4522).epsilon(2e-3));
}

TEST_CASE("with flag 0 the drone holds position: it brakes to a stop, it does not coast", "[bebop][airframe]") {
  Airframe a;
  for (int i = 0; i < 1000; ++i) a.step({1, 0, 50, 0, 0, 0}, {}, 0.02);
  const double v = a.velocity().forward_mps;
  a.step(Pcmd{}, {}, 1.0);  // 1 s at the hold lag of 0.25 s: e^-4 of the speed left
  CHECK(a.velocity().forward_mps == Approx(v * std::exp(-4.0)).epsilon(1e-6));
  // Flag 1 with a level attitude coasts on drag alone: e^-0.35 after 1 s.
  Airframe b;
  for (int i = 0; i < 1000; ++i) b.step({1, 0, 50, 0, 0, 0}, {}, 0.02);
  b.step({1, 0, 0, 0, 0, 0}, {}, 1.0);
  CHECK(b.velocity().forward_mps == Approx(v * std::exp(-0.35)).epsilon(1e-6));
}

TEST_CASE("yaw and gaz are percent of the rotation and vertical speed limits", "[bebop][airframe]") {
  Airframe a;
  a.step({0, 0, 0, 50, -40, 0}, {.max_tilt_deg = 10, .max_vertical_speed_mps = 2, .max_rotation_speed_dps = 90}, 10.0);
  CHECK(a.velocity().yaw_rate_rps == Approx(deg_to_rad(-0.5 * 90)).epsilon(1e-6));  // clockwise
  CHECK(a.velocity().up_mps == Approx(-0.8).epsilon(1e-6));                         // 40 % of 2 m/s down
}
