// The speed loop end to end: the driver flies the fake Bebop over loopback, the fake's airframe
// of another drag than the driver assumes (0.35/s), reporting its speed at the drone's 5 Hz; the
// fake's true position says how fast it went.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "loopback.hpp"

using namespace semvtr;
using namespace semvtr::bebop;
using namespace semvtr::bebop::testing;
using namespace std::chrono_literals;

namespace {

using Clock = std::chrono::steady_clock;

struct Sample {
  double t_s = 0, along_m = 0;
  double reported_mps = 0;  // the drone's speed report, forward
};

// Connects, takes off and waits until the drone hovers.
void hover(BebopLink& link) {
  link.connect();
  REQUIRE(link.wait_ready(3s));
  link.takeoff();
  REQUIRE(eventually([&] { return link.telemetry().flying_state == FlyingState::hovering; }, 6s));
}

// Commands `forward` every 25 ms (as a mission does) for `seconds` from hover, sampling the
// fake's true position along its heading at the start every 10 ms.
std::vector<Sample> fly_forward(FakeBebop& fake, BebopLink& link, double forward, double seconds) {
  std::this_thread::sleep_for(300ms);  // a speed report while hovering
  const Pose start = fake.pose();
  std::vector<Sample> out;
  const auto t0 = Clock::now();
  auto next_command = t0;
  while (Clock::now() - t0 < std::chrono::duration<double>(seconds)) {
    if (Clock::now() >= next_command) {
      link.command({forward, 0, 0, 0});
      next_command += 25ms;
    }
    const Pose p = fake.pose();
    out.push_back({std::chrono::duration<double>(Clock::now() - t0).count(),
                   (p.x - start.x) * std::cos(start.yaw) + (p.y - start.y) * std::sin(start.yaw),
                   body_speed(link.telemetry()).forward_mps});
    std::this_thread::sleep_for(10ms);
  }
  link.command(VelocityCommand::hover());
  return out;
}

// The mean speed over [from, to] seconds.
double mean_speed(const std::vector<Sample>& s, double from_s, double to_s) {
  const auto at = [&](double t) {
    return *std::find_if(s.begin(), s.end(), [&](const Sample& x) { return x.t_s >= t; });
  };
  const Sample a = at(from_s), b = at(to_s);
  return (b.along_m - a.along_m) / (b.t_s - a.t_s);
}

// The mean reported speed over [from, to] seconds.
double mean_reported(const std::vector<Sample>& s, double from_s, double to_s) {
  double sum = 0;
  int n = 0;
  for (const Sample& x : s)
    if (x.t_s >= from_s && x.t_s <= to_s) sum += x.reported_mps, ++n;
  return sum / n;
}

// The first time the speed over 0.1 s reached 63 % of `wanted` (the window's middle); -1: never.
double t63(const std::vector<Sample>& s, double wanted) {
  for (double t = 0; t + 0.1 < s.back().t_s; t += 0.01)
    if (mean_speed(s, t, t + 0.1) >= 0.63 * wanted) return t + 0.05;
  return -1;
}

void fly_step_with_drag(double drag) {
  FakeBebopOptions o = fake_options();
  o.airframe.drag_per_s = drag;
  FakeBebop fake(o);
  fake.start();
  BebopLink link(link_config(fake));
  hover(link);
  const std::vector<Sample> s = fly_forward(fake, link, 0.5, 4.0);
  // The loop holds the speed the drone reports; the fake's, like optical flow, reads the true
  // speed through a scale error of this flight (sigma 5 %) and the wind.
  CHECK(mean_reported(s, 3.0, 3.9) == Approx(0.5).margin(0.03));
  const double steady = mean_speed(s, 3.0, 3.9);
  // Open loop the steady speed would be 0.5 m/s x 0.35 / drag: 0.875 and 0.219 m/s.
  CHECK(steady == Approx(0.5).margin(0.08));
  // In the loop's model (speed_loop_test.cpp) 63 % after 0.34 s at drag 0.2 and 0.40 s at 0.8;
  // the PCMD's 25 ms and the 5 Hz reports on top. Open loop: 5 s and 1.25 s.
  INFO("drag " << drag << ": 63 % of " << steady << " m/s after " << t63(s, steady) << " s; reported "
               << mean_reported(s, 3.0, 3.9) << " m/s");
  CHECK(t63(s, steady) > 0.15);
  CHECK(t63(s, steady) < 0.6);

  link.land();
}

}  // namespace

TEST_CASE("the driver flies a speed step in about 0.4 s on a light airframe, drag 0.2 per s", "[bebop][link][flight]") {
  fly_step_with_drag(0.2);
}

TEST_CASE("the driver flies a speed step in about 0.4 s on a draggy airframe, drag 0.8 per s",
          "[bebop][link][flight]") {
  fly_step_with_drag(0.8);
}

TEST_CASE("without speed reports the driver flies the open loop's tilt", "[bebop][link][flight]") {
  FakeBebopOptions o = fake_options();
  o.navdata_interval_ms = 60000;  // no SpeedChanged during the test
  FakeBebop fake(o);
  fake.start();
  BebopLink link(link_config(fake));
  hover(link);
  // 0.5 m/s open loop: atan(0.5 * 0.35 / 9.81) = 1.02 deg = pitch 10 % of 10 deg (the loop's
  // first PCMD would be 0.35 * 0.5 + 2.5 * 0.5 = 1.425 m/s^2: 8.3 deg, 83 %).
  const auto pitched = [&] {
    link.command({0.5, 0, 0, 0});
    const auto p = fake.stats().last_pcmd;
    return p && p->pitch != 0;
  };
  REQUIRE(eventually(pitched, 1s));
  for (int i = 0; i < 20; ++i) {
    link.command({0.5, 0, 0, 0});
    std::this_thread::sleep_for(25ms);
    CHECK(fake.stats().last_pcmd->pitch == 10);
  }
  link.land();
}
