// The driver's speed loop (speed_loop.hpp) flying the fake's airframe model (airframe.hpp): the
// PCMD every 25 ms as the driver sends it, a speed report every 200 ms as the drone's 5 Hz
// SpeedChanged, the airframe stepped every 5 ms. Defaults: the loop assumes drag 0.35/s, gain
// 2.5/s, integral 3/s² within 30 % of the wanted speed, MaxTilt 10 deg, a command of 1.0 = 1 m/s.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "semvtr/drone/bebop/speed_loop.hpp"

using namespace semvtr;
using namespace semvtr::bebop;

namespace {

constexpr double kPlantStep_s = 0.005;

// The forward speed every 5 ms for duration_s while the loop flies forward(t) (a command
// fraction) on an airframe of drag_per_s (the loop assumes 0.35).
std::vector<double> fly(double drag_per_s, double duration_s, const std::function<double(double)>& forward,
                        const SpeedLoopConfig& config = {}) {
  const PcmdScale scale;
  Airframe airframe({.drag_per_s = drag_per_s});
  SpeedLoop loop(config, scale.airframe);
  std::vector<double> speed;
  Pcmd p;
  for (int i = 0; i * kPlantStep_s < duration_s; ++i) {
    const double t = i * kPlantStep_s;
    if (i % 40 == 0) loop.measured({airframe.velocity().forward_mps, airframe.velocity().left_mps}, t);
    if (i % 5 == 0) p = loop.pcmd({forward(t), 0, 0, 0}, scale, t);
    airframe.step(p, scale.limits, kPlantStep_s);
    speed.push_back(airframe.velocity().forward_mps);
  }
  return speed;
}

// The first time from `from_s` the speed has come 63 % of the way from `start` to `wanted`; -1: never.
double t63(const std::vector<double>& speed, double start, double wanted, double from_s = 0) {
  for (auto i = static_cast<std::size_t>(std::lround(from_s / kPlantStep_s)); i < speed.size(); ++i)
    if ((speed[i] - start) / (wanted - start) >= 0.63) return (i + 1) * kPlantStep_s - from_s;
  return -1;
}

double peak(const std::vector<double>& speed) { return *std::max_element(speed.begin(), speed.end()); }

// The proportional loop's first-order approach, the integral left out: dv/dt = 0.35 w + k (w - v)
// - drag v tends to (0.35 + k) w / (drag + k) with time constant 1 / (drag + k).
double t63_first_order(double drag, double k = 2.5) {
  const double settles = (0.35 + k) / (drag + k), tau = 1 / (drag + k);
  return -tau * std::log(1 - 0.63 / settles);
}

}  // namespace

TEST_CASE("the speed loop follows a speed step about as fast as the simulator whatever the drag",
          "[bebop][speed_loop]") {
  // 0.25 m/s from hover (the repeat's speed). First-order figures: drag 0.2: 0.336 s, 0.35: 0.349 s,
  // 0.8: 0.396 s; the integral makes them a little shorter. The simulator's vehicle: 0.25 s.
  for (const double drag : {0.2, 0.35, 0.8}) {
    INFO("drag " << drag);
    const std::vector<double> v = fly(drag, 10, [](double) { return 0.25; });
    CHECK(t63(v, 0, 0.25) == Approx(t63_first_order(drag)).margin(0.04));
    CHECK(t63(v, 0, 0.25) < 0.5);
    CHECK(peak(v) < 0.25 * 1.15);  // measured 1.11 at drag 0.2, none at 0.8
    // The integral removes what the wrong drag leaves (a proportional loop alone settles at
    // 2.85 / 2.7 = 1.056 and 2.85 / 3.3 = 0.864 of it), to the PCMD's whole percent.
    CHECK(v[static_cast<std::size_t>(2.5 / kPlantStep_s)] == Approx(0.25).margin(0.25 * 0.04));  // 2.5 s: 3.3 % at most
    CHECK(v.back() == Approx(0.25).margin(0.004));
  }
}

TEST_CASE("open loop the same step takes the drag's time constant", "[bebop][speed_loop]") {
  // pitch 5 % = 0.5 deg, terminal 9.81 tan(0.5 deg) / 0.35 = 0.2447 m/s: 63 % of 0.25 m/s after
  // -ln(1 - 0.1575 / 0.2447) / 0.35 = 2.948 s.
  SpeedLoopConfig open;
  open.enabled = false;
  CHECK(t63(fly(
                0.35, 6, [](double) { return 0.25; }, open),
            0, 0.25) == Approx(2.948).margin(0.01));
}

TEST_CASE("the integral does not wind up while the tilt is at its limit", "[bebop][speed_loop]") {
  // 6 m/s is beyond MaxTilt's terminal speed at drag 0.35 (9.81 tan(10 deg) / 0.35 = 4.94 m/s):
  // 8 s at full tilt, then 1 m/s. A wound-up integral would hold the tilt forward; held, the loop
  // brakes at once at full tilt back, dv/dt = -1.73 - 0.35 v: from 4.62 m/s, 63 % of the way
  // down (2.34 m/s) after ln(9.56 / 7.28) / 0.35 = 0.779 s, and does not undershoot.
  const std::vector<double> v = fly(0.35, 14, [](double t) { return t < 8 ? 6.0 : 1.0; });
  const double at_switch = v[static_cast<std::size_t>(8 / kPlantStep_s) - 1];
  CHECK(at_switch == Approx(4.94 * (1 - std::exp(-0.35 * 8))).margin(0.05));  // 4.62 m/s
  CHECK(t63(v, at_switch, 1.0, 8) == Approx(0.779).margin(0.03));
  CHECK(*std::min_element(v.begin() + static_cast<long>(8 / kPlantStep_s), v.end()) > 0.93);
  CHECK(v.back() == Approx(1.0).margin(0.02));
}

TEST_CASE("the loop's first PCMD is feed-forward plus the gain on the error", "[bebop][speed_loop]") {
  // From 0 m/s to 0.25 m/s forward and left: 0.35 * 0.25 + 2.5 * 0.25 = 0.7125 m/s², the tilt
  // atan(0.7125 / 9.81) = 4.154 deg = 42 % of 10 deg; left is roll to the left (negative).
  SpeedLoop loop;
  loop.measured({0, 0}, 0);
  CHECK(loop.pcmd({0.25, 0.25, 0.1, 0.2}, {}, 0) == Pcmd{1, -42, 42, -20, 10, 0});
  // Already at 0.25 m/s: the feed-forward alone, 0.51 deg = pitch 5 (the open loop's).
  SpeedLoop cruising;
  cruising.measured({0.25, 0}, 0);
  CHECK(cruising.pcmd({0.25, 0, 0, 0}, {}, 0).pitch == to_pcmd({0.25, 0, 0, 0}).pitch);
}

TEST_CASE("hover stays the drone's own hold and forgets the integral", "[bebop][speed_loop]") {
  SpeedLoop loop;
  const PcmdScale scale;
  // The drone reports 0.2 m/s for 0.25 m/s wanted, 2 s long: 0.35 * 0.25 + 2.5 * 0.05 = 0.2125
  // m/s² (1.24 deg, 12 %) and an integral of 3 * 0.05 * 2 = 0.3 m/s²: 0.5125, 2.99 deg, 30 %.
  for (int i = 0; i < 80; ++i) {
    if (i % 8 == 0) loop.measured({0.2, 0}, i * 0.025);
    loop.pcmd({0.25, 0, 0, 0}, scale, i * 0.025);
  }
  const double t = 2;
  loop.measured({0.2, 0}, t);
  CHECK(loop.pcmd({0.25, 0, 0, 0}, scale, t).pitch == 30);
  CHECK(loop.pcmd(VelocityCommand::hover(), scale, t + 0.025) == Pcmd{});
  loop.measured({0.2, 0}, t + 0.05);
  CHECK(loop.pcmd({0.25, 0, 0, 0}, scale, t + 0.05).pitch == 12);
  // A yaw alone is no horizontal command: roll and pitch stay 0 with flag 0.
  CHECK(loop.pcmd({0, 0, 0, 0.5}, scale, t + 0.075) == Pcmd{0, 0, 0, -50, 0, 0});
}

TEST_CASE("without a fresh speed report the loop falls back to the open loop", "[bebop][speed_loop]") {
  SpeedLoop loop;  // stale after 500 ms
  const VelocityCommand c{0.25, 0, 0, 0};
  CHECK(loop.pcmd(c, {}, 0) == to_pcmd(c));  // no report yet
  loop.measured({0, 0}, 0);
  CHECK(loop.pcmd(c, {}, 0).pitch == 42);
  CHECK(loop.pcmd(c, {}, 0.5).pitch != to_pcmd(c).pitch);
  CHECK(loop.pcmd(c, {}, 0.525) == to_pcmd(c));
  SpeedLoopConfig off;
  off.enabled = false;
  SpeedLoop disabled(off);
  disabled.measured({0, 0}, 0);
  CHECK(disabled.pcmd(c, {}, 0) == to_pcmd(c));
}

TEST_CASE("a bypassed PCMD is flown by the prediction and clears the integral", "[bebop][speed_loop]") {
  SpeedLoop loop;
  loop.measured({0, 0}, 0);
  for (int i = 0; i < 8; ++i) loop.pcmd({0.25, 0, 0, 0}, {}, i * 0.025);
  loop.measured({0, 0}, 0.2);  // the integral grows
  loop.bypassed(Pcmd{}, 1.0);  // hover sent by the driver: the hold brakes with 0.25 s
  loop.measured({0.4, 0}, 1.0);
  loop.bypassed(Pcmd{}, 1.25);
  CHECK(loop.predicted().forward_mps == Approx(0.4 * std::exp(-1.0)).epsilon(1e-6));
  loop.measured({0, 0}, 1.3);
  CHECK(loop.pcmd({0.25, 0, 0, 0}, {}, 1.3).pitch == 42);  // no integral left
}

TEST_CASE("the world-frame speed is turned into the body's axes by the yaw", "[bebop][speed_loop]") {
  Telemetry t;
  t.yaw_rad = std::numbers::pi / 2;  // facing north (world +y)
  t.speed_y_mps = 1;
  CHECK(body_speed(t).forward_mps == Approx(1));
  CHECK(body_speed(t).left_mps == Approx(0).margin(1e-12));
  t.speed_y_mps = 0;
  t.speed_x_mps = 1;  // east is on the right
  CHECK(body_speed(t).forward_mps == Approx(0).margin(1e-12));
  CHECK(body_speed(t).left_mps == Approx(-1));
}
