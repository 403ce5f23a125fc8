#include <catch2/catch.hpp>

#include <numbers>

#include "semvtr/core/mission.hpp"
#include "synthetic.hpp"

using namespace semvtr;

TEST_CASE("the taught path to the end counts metres and leaves the turns out", "[mission][blind_end]") {
  // Keyframes 1 m apart with a quarter turn between the second and the third, which the teach's
  // odometer counted as 0.5 m a radian on top of the metre flown.
  Route route;
  const double turn = 0.5 * std::numbers::pi / 2;
  const double odometer[] = {0.0, 1.0, 2.0 + turn, 3.0 + turn};
  const double heading[] = {0.0, 0.0, std::numbers::pi / 2, std::numbers::pi / 2};
  for (int i = 0; i < 4; ++i) {
    route.keyframes.push_back(test::keyframe({}, i * 0.2, heading[i]));
    route.keyframes.back().odometer_m = odometer[i];
  }
  const auto to_end = taught_path_to_end(route, 0.5);
  REQUIRE(to_end.size() == 4);
  CHECK(to_end[0] == Approx(3.0));
  CHECK(to_end[1] == Approx(2.0));
  CHECK(to_end[2] == Approx(1.0));
  CHECK(to_end[3] == 0.0);
  route.keyframes[2].odometer_m.reset();  // a teach whose vehicle reported no velocity there
  CHECK(taught_path_to_end(route, 0.5).empty());
}

namespace {

std::vector<Detection> objects(const Scene& s) { return s.objects; }

// The 120-keyframe corridor, each keyframe 0.1 m of path further than the one before.
std::shared_ptr<const Route> corridor_with_odometer(const test::Corridor& corridor) {
  Route route = corridor.teach(120);
  for (std::size_t i = 0; i < route.keyframes.size(); ++i) route.keyframes[i].odometer_m = 0.1 * static_cast<double>(i);
  return std::make_shared<const Route>(std::move(route));
}

struct BlindFlight {
  int last_seen = -1;    // the keyframe matched on the last view that showed objects
  int finished_on = -1;  // the blind view on which the route finished (-1: not within 20)
  bool followed = true;  // every blind view before it still flew forward along the route
};

// The corridor with every landmark the end's keyframes saw taken away (those from keyframe 117 on).
test::Corridor emptied_end(test::Corridor corridor) {
  std::erase_if(corridor.landmarks, [](const test::Landmark& l) { return l.position >= 117.0; });
  return corridor;
}

// Views of the emptied corridor from keyframe 90 to 110 flown at the teach's 0.1 m a view, then
// `stuck` more views of keyframe 110 and blind views, flown at 0.11 m a view; with the end by the
// path flown at most `max_m` from the end.
BlindFlight fly_into_an_emptied_end(double max_m, int stuck = 0) {
  const auto taught = test::make_corridor(120, 17);
  const auto corridor = emptied_end(taught);
  Config c;
  c.mission.keyframe_interval_s = 0.2;
  c.mission.end_blind_max_m = max_m;
  Mission m(c);
  m.start_repeat(corridor_with_odometer(taught));
  std::mt19937_64 rng(5);
  VehicleState v;
  v.v_world = WorldVelocity{0.5, 0.0};
  BlindFlight out;
  int f = 0;
  for (int s = 90; s <= 110; ++s, ++f) {
    const auto step = m.observe(f * 0.2, objects(corridor.observe(s, rng)), v);
    if (step.repeat && step.repeat->keyframe) out.last_seen = step.repeat->keyframe->value;
  }
  v.v_world = WorldVelocity{0.55, 0.0};
  for (int k = 0; k < stuck; ++k, ++f) m.observe(f * 0.2, objects(corridor.observe(110, rng)), v);
  for (int k = 1; k <= 20; ++k, ++f) {
    const auto step = m.observe(f * 0.2, {}, v);
    if (step.state == MissionState::finished) {
      out.finished_on = k;
      break;
    }
    out.followed = out.followed && step.state == MissionState::repeating && step.command.forward > 0.0;
  }
  return out;
}

}  // namespace

TEST_CASE("where the end's objects are gone, the route ends where the path flown covers the taught path",
          "[mission][blind_end]") {
  const BlindFlight flight = fly_into_an_emptied_end(1.5);
  REQUIRE(flight.last_seen == 110);
  // 0.9 m of taught path from keyframe 110 to 119; 0.11 m a view: 0.88 m after 8 views, 0.99 after 9.
  CHECK(flight.finished_on == 9);
  CHECK(flight.followed);
}

TEST_CASE("a match that stays behind while the drone flies on does not move the end farther", "[mission][blind_end]") {
  // Eight more views of keyframe 110 flown over 0.88 m: the end stays 0.9 m past the first view of
  // it, so the first blind view (0.99 m) ends the route, not the ninth (0.9 m past the last).
  CHECK(fly_into_an_emptied_end(1.5, 8).finished_on == 1);
}

TEST_CASE("once the end's objects were seen near the end, the end by the path flown does not count",
          "[mission][blind_end]") {
  // The same flight with the end's objects seen on views 1-6 after keyframe 110 (their size read,
  // short of the taught one), then missed: their size is what tells the end there (the size trend
  // off, so that nothing else ends the route on the blind views).
  const auto corridor = test::make_corridor(120, 17);
  Config c;
  c.mission.keyframe_interval_s = 0.2;
  c.mission.end_blind_max_m = 1.5;
  c.mission.end_trend.enabled = false;
  Mission m(c);
  m.start_repeat(corridor_with_odometer(corridor));
  std::mt19937_64 rng(5);
  VehicleState v;
  v.v_world = WorldVelocity{0.5, 0.0};
  int f = 0;
  for (int s = 90; s <= 110; ++s, ++f) m.observe(f * 0.2, objects(corridor.observe(s, rng)), v);
  REQUIRE(m.state() == MissionState::repeating);
  for (int k = 1; k <= 6; ++k, ++f) {
    const auto step = m.observe(f * 0.2, objects(corridor.observe(110 + k, rng)), v);
    REQUIRE(step.repeat);
    CHECK(step.repeat->end_scale.has_value());
  }
  for (int k = 1; k <= 20; ++k, ++f) CHECK(m.observe(f * 0.2, {}, v).state != MissionState::finished);
}

TEST_CASE("an end farther than the bound from the last view flies no farther blind", "[mission][blind_end]") {
  // 0.9 m to go from keyframe 110: beyond a bound of 0.5 m the drone searches as before.
  const BlindFlight bounded = fly_into_an_emptied_end(0.5);
  CHECK(bounded.finished_on == -1);
  CHECK_FALSE(bounded.followed);
  const BlindFlight off = fly_into_an_emptied_end(0.0);
  CHECK(off.finished_on == -1);
}

TEST_CASE("objects in view that the matcher cannot place end the blind flight", "[mission][blind_end]") {
  // The approach to keyframe 110 of the emptied corridor, then views of one airplane, a class the
  // route never saw: lost, not blind, so the drone searches and the route does not end.
  const auto taught = test::make_corridor(120, 17);
  const auto corridor = emptied_end(taught);
  Config c;
  c.mission.keyframe_interval_s = 0.2;
  c.mission.end_blind_max_m = 1.5;
  Mission m(c);
  m.start_repeat(corridor_with_odometer(taught));
  std::mt19937_64 rng(5);
  VehicleState v;
  v.v_world = WorldVelocity{0.5, 0.0};
  int f = 0;
  for (int s = 90; s <= 110; ++s, ++f) m.observe(f * 0.2, objects(corridor.observe(s, rng)), v);
  REQUIRE(m.state() == MissionState::repeating);
  const std::vector<Detection> airplane{{4, "airplane", {400, 200, 460, 260}, 0.9f}};
  Mission::Step step;
  for (int k = 1; k <= 20; ++k, ++f) step = m.observe(f * 0.2, airplane, v);
  CHECK(step.state == MissionState::relocalizing);
  CHECK(step.command.forward == 0.0);
}
