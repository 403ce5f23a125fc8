// The experiment runner end to end: teach the default world with the autopilot, repeat fixed
// seeds to success, and replay a trial exactly.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <sstream>

#include "experiment/experiment.hpp"
#include "semvtr/core/mission.hpp"

using namespace semvtr;

namespace {

const experiment::TeachResult& taught() {
  static const experiment::TeachResult t = experiment::teach(default_world(), Config{}, 1);
  return t;
}

}  // namespace

TEST_CASE("teaching the default world records the rounded path", "[experiment]") {
  const auto& t = taught();
  // 4 + 5 + 2.4 m of segments; each of the two corners (r = 0.4 m) cuts 2r - pi r / 2.
  const double r = 0.4;
  CHECK(t.path_length_m == Approx(11.4 - 2 * (2 * r - std::numbers::pi * r / 2)).margin(1e-6));
  // At 0.22 m/s, plus the autopilot's start-up lag and its slow-down before the end (< 3 s).
  CHECK(t.duration_s >= t.path_length_m / 0.22);
  CHECK(t.duration_s <= t.path_length_m / 0.22 + 3.0);
  // Detector frames at 15 Hz: the first frame 0.18 s after a keyframe is the third, so one
  // keyframe every 0.2 s.
  CHECK(static_cast<double>(t.route.size()) == Approx(t.duration_s / 0.2).margin(2));
  for (const auto& kf : t.route.keyframes) CHECK_FALSE(kf.scene.objects.empty());
}

TEST_CASE("fixed seeds repeat the default world to its end", "[experiment]") {
  const World world = default_world();
  const Point2 end = world.teach.path.back();
  for (std::uint64_t seed : {1006u, 1012u, 1016u}) {
    const auto trial = experiment::run_trial(world, taught().route, Config{}, seed);
    INFO("seed " << seed << ": " << trial.outcome << " " << trial.detail);
    CHECK(trial.outcome == "success");
    CHECK(trial.endpoint_error_m <= world.repeat.success_radius_m);
    CHECK(std::hypot(trial.path.back().x - end.x, trial.path.back().y - end.y) == Approx(trial.endpoint_error_m));
    CHECK(trial.relocalized_after_s >= 0);
    // Repeated to within the success radius of the path's end (the end hold may stop just short).
    CHECK(trial.route_fraction * taught().path_length_m >= taught().path_length_m - world.repeat.success_radius_m);
    CHECK(trial.route_fraction <= 1.0);
  }
}

TEST_CASE("a seed replays a trial exactly", "[experiment]") {
  const World world = default_world();
  std::ostringstream a, b;
  const auto first = experiment::run_trial(world, taught().route, Config{}, 1042, &a);
  const auto again = experiment::run_trial(world, taught().route, Config{}, 1042, &b);
  CHECK(first.outcome == again.outcome);
  CHECK(first.completion_time_s == again.completion_time_s);
  CHECK(a.str() == b.str());  // every tick's pose, match and command
  CHECK_FALSE(a.str().empty());
}

TEST_CASE("a teach past nothing the detector knows reports the stretch blind", "[experiment]") {
  CHECK(blind_stretches(taught().route, Config{}.mission).empty());
  // The default world without the objects its last leg faces (south of y = 3.5 m, east of the
  // divider): the detector sees almost nothing there, a repeat would get lost.
  World world = default_world();
  std::erase_if(world.objects, [](const auto& o) { return o.position.y < 3.5 && o.position.x > 5.5; });
  const auto t = experiment::teach(world, Config{}, 1);
  const auto blind = blind_stretches(t.route, Config{}.mission);
  REQUIRE_FALSE(blind.empty());
  // The last leg (2.4 m south at 0.22 m/s) starts about 11 s before the teach's end.
  CHECK(blind.back().from_s >= t.duration_s - 12.0);
  CHECK(blind.back().to_s - blind.back().from_s >= Config{}.mission.blind_min_s);
}
