// The drift series (world_drift.hpp): day 0 is the world itself; objects move and go
// progressively, never onto the teach path; one seed gives the same days.

#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "semvtr/drone/world.hpp"
#include "semvtr/drone/world_drift.hpp"
#include "semvtr/drone/world_generator.hpp"

using namespace semvtr;

namespace {

std::map<std::string, WorldObject> by_id(const World& w) {
  std::map<std::string, WorldObject> out;
  for (const auto& o : w.objects) out[o.id] = o;
  return out;
}

// Each object's id and place, to compare worlds by.
std::vector<std::tuple<std::string, double, double>> places(const World& w) {
  std::vector<std::tuple<std::string, double, double>> out;
  for (const auto& o : w.objects) out.emplace_back(o.id, o.position.x, o.position.y);
  return out;
}

}  // namespace

TEST_CASE("day 0 of a drift series is the world as taught", "[sim][drift]") {
  const World base = default_world();
  const World day0 = drift_world(base, 0, 7);
  CHECK(places(day0) == places(base));
  CHECK(day0.detector.recall == base.detector.recall);
  CHECK(day0.name == base.name + "-day-0");
}

TEST_CASE("removals come one after another: 30 % of 18 objects, 5, gone by day 10", "[sim][drift]") {
  const World base = default_world();
  REQUIRE(base.objects.size() == 18);
  std::size_t before = base.objects.size();
  for (int day = 1; day <= 10; ++day) {
    const std::size_t now = drift_world(base, day, 7).objects.size();
    CHECK(now <= before);
    CHECK(before - now <= 1);
    before = now;
  }
  CHECK(before == 13);
  CHECK(drift_world(base, 14, 7).objects.size() == 13);  // later days keep the last day's removals
}

TEST_CASE("a moved object drifts at most step_m a day and never nearer than 0.6 m to the path", "[sim][drift]") {
  const World base = default_world();
  const auto taught = by_id(base);
  int moved = 0;
  for (int day = 1; day <= 10; ++day) {
    const World w = drift_world(base, day, 3);
    for (const auto& o : w.objects) {
      const auto& t = taught.at(o.id);
      const double d = std::hypot(o.position.x - t.position.x, o.position.y - t.position.y);
      CHECK(d <= 0.08 * day + 1e-9);
      if (day == 10 && d > 0) ++moved;
    }
    CHECK(path_clearance_m(w) >= std::min(0.6, path_clearance_m(base)) - 1e-9);
  }
  CHECK(moved >= 1);
  CHECK(moved <= 9);  // half the objects at most
}

TEST_CASE("one seed gives the same day, another seed another drift", "[sim][drift]") {
  const World base = default_world();
  CHECK(places(drift_world(base, 6, 11)) == places(drift_world(base, 6, 11)));
  CHECK(places(drift_world(base, 6, 11)) != places(drift_world(base, 6, 12)));
}

TEST_CASE("the lights dim the detector by the day's level: at level L recall x (1 - 0.13 L)", "[sim][drift]") {
  const World base = default_world();
  for (int day = 1; day <= 5; ++day) {
    const double level = drift_light_level(day, 9);
    CHECK(level >= 0);
    CHECK(level <= 1);
    CHECK(drift_world(base, day, 9).detector.recall == Approx(base.detector.recall * (1 - 0.13 * level)));
  }
  DriftConfig steady;
  steady.lights = false;
  CHECK(drift_world(base, 5, 9, steady).detector.recall == base.detector.recall);
}
