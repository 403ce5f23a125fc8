#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <numbers>

#include "semvtr/core/angles.hpp"
#include "semvtr/core/sequence_matcher.hpp"
#include "semvtr/core/similarity.hpp"
#include "synthetic.hpp"

using namespace semvtr;

namespace {

MatcherConfig config() {
  MatcherConfig m;
  m.window = 10;
  return m;
}

// Flies the corridor from `start` at `speed` keyframes per observation and returns the result.
MatchResult fly(SequenceMatcher& matcher, const test::Corridor& c, double start, double speed, int observations,
                std::mt19937_64& rng) {
  MatchResult r;
  for (int t = 0; t < observations; ++t) r = matcher.add_observation(c.observe(start + speed * t, rng, 2.0, 0.9));
  return r;
}

// A 300-keyframe corridor whose stretch 40..70 is copied to 200..230: without memory both
// places are equally good.
test::Corridor lookalike_corridor() {
  auto corridor = test::make_corridor(300, 9);
  std::vector<test::Landmark> copy;
  for (const auto& l : corridor.landmarks)
    if (l.position >= 40 && l.position < 70 + corridor.view) copy.push_back(l);
  std::erase_if(corridor.landmarks, [](const test::Landmark& l) { return l.position >= 200 && l.position < 242; });
  for (auto l : copy) l.position += 160, corridor.landmarks.push_back(l);
  corridor.sort();
  return corridor;
}

}  // namespace

TEST_CASE("the matcher recovers the true keyframe within 2 and the velocity", "[matcher]") {
  const auto corridor = test::make_corridor(290, 7);
  auto route = std::make_shared<const Route>(corridor.teach(290));
  for (double speed : {0.5, 1.0, 1.5}) {
    SequenceMatcher matcher(route, config(), SimilarityConfig{});
    std::mt19937_64 rng(11);
    const double start = 100.0;
    const MatchResult r = fly(matcher, corridor, start, speed, 12, rng);
    const double truth = start + speed * 11;
    INFO("speed " << speed);
    CHECK(r.localized);
    CHECK(std::abs(r.index.value - truth) <= 2.0);
    CHECK(r.velocity == Approx(speed).margin(0.25));
  }
}

TEST_CASE("the matcher is not localized before its window is full", "[matcher]") {
  const auto corridor = test::make_corridor(100, 3);
  auto route = std::make_shared<const Route>(corridor.teach(100));
  SequenceMatcher matcher(route, config(), SimilarityConfig{});
  std::mt19937_64 rng(1);
  for (int t = 0; t < 9; ++t) CHECK_FALSE(matcher.add_observation(corridor.observe(20 + t, rng)).localized);
  CHECK(matcher.add_observation(corridor.observe(29, rng)).localized);
}

TEST_CASE("the fast search agrees with the brute-force reference", "[matcher]") {
  const auto corridor = test::make_corridor(200, 5);
  auto route = std::make_shared<const Route>(corridor.teach(200));
  MatcherConfig m = config();
  m.local_search = false;
  m.prior_min_matches = 1000;  // no prior: both search the same thing
  m.relocalization_prior_sigma = 0;
  SequenceMatcher matcher(route, m, SimilarityConfig{});
  std::mt19937_64 rng(2);
  std::vector<Scene> window;
  for (int t = 0; t < 14; ++t) {
    Scene s = corridor.observe(50 + 0.8 * t, rng, 3.0, 0.85);
    window.push_back(s);
    if (window.size() > 10) window.erase(window.begin());
    const MatchResult fast = matcher.add_observation(s);
    const MatchResult ref = brute_force_match(*route, window, m, SimilarityConfig{});
    CHECK(fast.index.value == ref.index.value);
    CHECK(fast.velocity == Approx(ref.velocity));
    CHECK(fast.score == Approx(ref.score).epsilon(1e-4));
    CHECK(fast.margin == Approx(ref.margin).epsilon(1e-4));
  }
}

TEST_CASE("the prior holds the right place against a look-alike taught elsewhere", "[matcher]") {
  const auto corridor = lookalike_corridor();
  auto route = std::make_shared<const Route>(corridor.teach(300));

  MatcherConfig m = config();
  SequenceMatcher matcher(route, m, SimilarityConfig{});
  std::mt19937_64 rng(4);
  // Localize well before the look-alike, then fly into it.
  MatchResult r = fly(matcher, corridor, 20, 1.0, 20, rng);
  REQUIRE(r.localized);
  for (int t = 0; t < 25; ++t) {
    const double truth = 40 + t;
    r = matcher.add_observation(corridor.observe(truth, rng, 2.0, 0.9));
    INFO("t " << t << " truth " << truth << " matched " << r.index.value);
    CHECK(std::abs(r.index.value - truth) <= 3.0);
  }
  CHECK(matcher.prior().active);
}

TEST_CASE("without a prior the look-alike is ambiguous and the margin says so", "[matcher]") {
  const auto corridor = lookalike_corridor();
  auto route = std::make_shared<const Route>(corridor.teach(300));
  MatcherConfig m = config();
  m.relocalization_prior_sigma = 0;
  SequenceMatcher matcher(route, m, SimilarityConfig{});
  std::mt19937_64 rng(4);
  const MatchResult r = fly(matcher, corridor, 50, 1.0, 10, rng);
  CHECK(r.margin < 1.15);  // the copy 160 keyframes away scores about as well
  CHECK_FALSE(r.localized);
}

namespace {

// The look-alike corridor with its copy (keyframes 190..250) taught facing north, the rest east.
std::shared_ptr<const Route> lookalike_route_with_headings(const test::Corridor& corridor) {
  Route route = corridor.teach(300);
  for (std::size_t i = 0; i < route.keyframes.size(); ++i)
    route.keyframes[i].heading_rad = i >= 190 && i < 250 ? std::numbers::pi / 2 : 0.0;
  return std::make_shared<const Route>(std::move(route));
}

MatchResult fly_facing(SequenceMatcher& matcher, const test::Corridor& c, double start, double heading_rad,
                       std::mt19937_64& rng) {
  MatchResult r;
  for (int t = 0; t < 10; ++t) r = matcher.add_observation(c.observe(start + t, rng, 2.0, 0.9), heading_rad);
  return r;
}

}  // namespace

TEST_CASE("with the heading the look-alike taught facing another way scores nothing", "[matcher]") {
  const auto corridor = lookalike_corridor();
  const auto route = lookalike_route_with_headings(corridor);
  for (const double start : {50.0, 210.0}) {
    // A compass 15 deg off still keeps the copy, taught 90 deg away, beyond the 70 deg gate.
    for (const double error_deg : {0.0, 15.0}) {
      SequenceMatcher matcher(route, config(), SimilarityConfig{});
      std::mt19937_64 rng(4);
      const double facing = (start > 100 ? std::numbers::pi / 2 : 0.0) + deg_to_rad(error_deg);
      const MatchResult r = fly_facing(matcher, corridor, start, facing, rng);
      INFO("start " << start << " compass error " << error_deg << " matched " << r.index.value);
      CHECK(r.localized);
      CHECK(std::abs(r.index.value - (start + 9)) <= 2.0);
    }
  }
}

TEST_CASE("the heading gate is off when set to 0", "[matcher]") {
  const auto corridor = lookalike_corridor();
  MatcherConfig m = config();
  m.max_heading_difference_deg = 0;
  m.relocalization_prior_sigma = 0;  // nor the start prior
  SequenceMatcher matcher(lookalike_route_with_headings(corridor), m, SimilarityConfig{});
  std::mt19937_64 rng(4);
  CHECK_FALSE(fly_facing(matcher, corridor, 50, 0.0, rng).localized);  // ambiguous, as without a heading
}

TEST_CASE("relocalizing, the look-alike nearer the start wins until the first match", "[matcher]") {
  const auto corridor = lookalike_corridor();
  SequenceMatcher matcher(std::make_shared<const Route>(corridor.teach(300)), config(), SimilarityConfig{});
  std::mt19937_64 rng(4);
  const MatchResult r = fly(matcher, corridor, 50, 1.0, 10, rng);
  INFO("matched " << r.index.value);
  CHECK(r.localized);
  CHECK(std::abs(r.index.value - 59) <= 2);  // not the copy at 219
}

TEST_CASE("lost for a while, the look-alike nearer where it was lost wins", "[matcher]") {
  const auto corridor = lookalike_corridor();
  SequenceMatcher matcher(std::make_shared<const Route>(corridor.teach(300)), config(), SimilarityConfig{});
  std::mt19937_64 rng(4);
  REQUIRE(fly(matcher, corridor, 160, 1.0, 20, rng).localized);  // up to 179
  MatchResult r;
  for (int t = 0; t < 25; ++t) r = matcher.add_observation(Scene{});  // the history is forgotten
  REQUIRE_FALSE(r.localized);
  r = fly(matcher, corridor, 205, 1.0, 10, rng);
  INFO("matched " << r.index.value);
  CHECK(r.localized);
  CHECK(std::abs(r.index.value - 214) <= 2);  // the copy, not the original at 54
}

TEST_CASE("the matcher relocalizes after a kidnap", "[matcher]") {
  const auto corridor = test::make_corridor(290, 21);
  auto route = std::make_shared<const Route>(corridor.teach(290));
  SequenceMatcher matcher(route, config(), SimilarityConfig{});
  std::mt19937_64 rng(8);
  MatchResult r = fly(matcher, corridor, 30, 1.0, 15, rng);
  REQUIRE(r.localized);
  REQUIRE(std::abs(r.index.value - 44) <= 2);
  // Carried to 200 and flown on: the local search collapses, the global one finds the new place.
  bool back = false;
  for (int t = 0; t < 30 && !back; ++t) {
    r = matcher.add_observation(corridor.observe(200 + t, rng, 2.0, 0.9));
    back = r.localized && std::abs(r.index.value - (200 + t)) <= 2;
  }
  CHECK(back);
}

TEST_CASE("once localized on a long route, tracking is local and on the true keyframe", "[matcher]") {
  const auto corridor = test::make_corridor(2000, 13);
  auto route = std::make_shared<const Route>(corridor.teach(2000));
  SequenceMatcher matcher(route, config(), SimilarityConfig{});
  std::mt19937_64 rng(3);
  MatchResult r = fly(matcher, corridor, 900, 1.0, 20, rng);
  REQUIRE(r.localized);
  CHECK(r.local);
  CHECK(std::abs(r.index.value - 919) <= 2);
}

TEST_CASE("the heatmap window holds the score columns", "[matcher]") {
  const auto corridor = test::make_corridor(100, 3);
  auto route = std::make_shared<const Route>(corridor.teach(100));
  SequenceMatcher matcher(route, config(), SimilarityConfig{});
  std::mt19937_64 rng(1);
  Scene newest;
  for (int t = 0; t < 10; ++t) matcher.add_observation(newest = corridor.observe(30 + t, rng, 2.0));
  const HeatmapWindow h = matcher.heatmap(200);
  CHECK(h.cols == 10);
  CHECK(h.bin == 1);
  REQUIRE(h.rows > 0);
  // The newest observation (last column) is at keyframe 39: its cell is the exact scene score.
  const int row = 39 - h.first_keyframe;
  REQUIRE(row >= 0);
  REQUIRE(row < h.rows);
  CHECK(h.values[static_cast<std::size_t>(row * h.cols + 9)] ==
        Approx(scene_similarity(newest, route->keyframes[39].scene, SimilarityConfig{})));
  REQUIRE(h.best);
  CHECK(h.best->index.value == Approx(39).margin(2));
}

TEST_CASE("a drone waiting at the start of the route localizes before it moves", "[matcher]") {
  // Every line through keyframe 1 runs off the route's start; the part that exists decides.
  const auto corridor = test::make_corridor(100, 3);
  auto route = std::make_shared<const Route>(corridor.teach(100));
  SequenceMatcher matcher(route, config(), SimilarityConfig{});
  std::mt19937_64 rng(2);
  MatchResult r;
  for (int t = 0; t < 10; ++t) r = matcher.add_observation(corridor.observe(1.0, rng, 2.0, 0.95));
  CHECK(r.localized);
  CHECK(r.index.value <= 4);
  // Judged on the cells that exist, the start scores like a place in the middle of the route.
  SequenceMatcher mid(route, config(), SimilarityConfig{});
  MatchResult m;
  for (int t = 0; t < 10; ++t) m = mid.add_observation(corridor.observe(50.0, rng, 2.0, 0.95));
  CHECK(r.sequence_score > 0.8 * m.sequence_score);
}

TEST_CASE("standing still on a stretch taught twice, the drone localizes on the pass nearer the start", "[matcher]") {
  // Keyframes 0.03 landmark gaps apart: to a drone that does not move the views 15
  // keyframes along look alike, and the margin over them says nothing; over the other pass it does.
  const auto corridor = lookalike_corridor();
  const auto route = std::make_shared<const Route>(corridor.teach(10000, 0.03));
  const auto stand = [&](const MatcherConfig& m) {
    SequenceMatcher matcher(route, m, SimilarityConfig{});
    std::mt19937_64 rng(6);
    MatchResult r;
    for (int t = 0; t < 10; ++t) r = matcher.add_observation(corridor.observe(50.0, rng, 2.0, 0.9));
    return r;
  };
  MatcherConfig m = config();
  m.relocalization_prior_sigma = 3000;  // the start prior, over this route's 10000 keyframes
  const MatchResult r = stand(m);
  INFO("matched " << r.index.value << " margin " << r.margin);
  CHECK(r.localized);
  CHECK(std::abs(r.index.value - 1667) <= 60);  // not the copy at 7000
  m.plateau_radius = 0;
  const MatchResult q = stand(m);
  INFO("radius only: matched " << q.index.value << " margin " << q.margin);
  CHECK_FALSE(q.localized);
}

TEST_CASE("relocalizing, a view of one object does not give the first fix", "[matcher]") {
  const auto corridor = test::make_corridor(300, 21);
  const auto route = std::make_shared<const Route>(corridor.teach(300));
  const auto last_with_one_object = [&](int min_objects) {
    MatcherConfig m = config();
    m.relocalize_min_objects = min_objects;
    SequenceMatcher matcher(route, m, SimilarityConfig{});
    std::mt19937_64 rng(5);
    fly(matcher, corridor, 100, 1.0, 9, rng);
    Scene one = corridor.observe(109, rng);
    REQUIRE(one.objects.size() >= 2);
    one.objects.resize(1);
    return matcher.add_observation(one);
  };
  CHECK_FALSE(last_with_one_object(2).localized);
  CHECK(last_with_one_object(1).localized);  // the nine before carry it
  // Once localized, one object in view is enough to stay so.
  SequenceMatcher matcher(route, config(), SimilarityConfig{});
  std::mt19937_64 rng(5);
  REQUIRE(fly(matcher, corridor, 100, 1.0, 10, rng).localized);
  Scene one = corridor.observe(110, rng);
  one.objects.resize(1);
  CHECK(matcher.add_observation(one).localized);
}

namespace {

// The corridor's route with each keyframe's odometer reading: 0.05 m per keyframe.
std::shared_ptr<const Route> route_with_odometer(const test::Corridor& corridor, int keyframes) {
  Route route = corridor.teach(keyframes);
  for (std::size_t i = 0; i < route.keyframes.size(); ++i)
    route.keyframes[i].odometer_m = 0.05 * static_cast<double>(i);
  return std::make_shared<const Route>(std::move(route));
}

// Localizes at 1 keyframe per observation from keyframe 50 with the vehicle's odometer reading
// 3 m more than the teach's there, then sees nothing for 6 observations while it flies on
// `blind_speed` keyframes per observation by its odometer. Returns the last true position.
double localize_then_fly_blind(SequenceMatcher& matcher, const test::Corridor& corridor, double blind_speed) {
  std::mt19937_64 rng(7);
  double s = 50;
  for (int t = 0; t < 15; ++t, s += 1) matcher.add_observation(corridor.observe(s, rng, 2.0, 0.9), {}, 3.0 + 0.05 * s);
  REQUIRE(matcher.last()->localized);
  s -= 1;
  for (int t = 0; t < 6; ++t) {
    s += blind_speed;
    matcher.add_observation(Scene{}, {}, 3.0 + 0.05 * s);
  }
  return s;
}

}  // namespace

TEST_CASE("with the vehicle's odometer the prior follows the path flown, not the matched velocity", "[matcher]") {
  const auto corridor = test::make_corridor(290, 7);
  SequenceMatcher matcher(route_with_odometer(corridor, 290), config(), SimilarityConfig{});
  // Seeing nothing, it flew 3 keyframes per observation: 18 keyframes beyond its last match.
  const double truth = localize_then_fly_blind(matcher, corridor, 3.0);
  REQUIRE(matcher.prior().active);
  CHECK(matcher.prior().center == Approx(truth).margin(2.0));
}

TEST_CASE("without odometer readings in the route the prior goes by the matched velocity", "[matcher]") {
  const auto corridor = test::make_corridor(290, 7);
  SequenceMatcher matcher(std::make_shared<const Route>(corridor.teach(290)), config(), SimilarityConfig{});
  const double truth = localize_then_fly_blind(matcher, corridor, 3.0);
  REQUIRE(matcher.prior().active);
  // The line carried on at about 1 keyframe per observation: well short of the 18 flown.
  INFO("prior at " << matcher.prior().center << ", truth " << truth);
  CHECK(matcher.prior().center < truth - 8);
}

TEST_CASE("an odometer reading off by a constant does not move the prior", "[matcher]") {
  // The teach's odometer starts at 0, the repeat's at 3 m: only differences since a match count.
  const auto corridor = test::make_corridor(290, 7);
  SequenceMatcher matcher(route_with_odometer(corridor, 290), config(), SimilarityConfig{});
  const double truth = localize_then_fly_blind(matcher, corridor, 1.0);
  CHECK(matcher.prior().center == Approx(truth).margin(2.0));
}

namespace {

// Localizes at 1 keyframe per observation from keyframe 50 with the odometer agreeing (3 m
// ahead of the teach's reading), then keeps seeing the corridor advance 1 keyframe per
// observation for `on` more observations while the odometer says the vehicle stands still:
// the views ahead are look-alikes of where it is. Returns where it stopped.
double localize_then_stand_seeing_ahead(SequenceMatcher& matcher, const test::Corridor& corridor, int on) {
  std::mt19937_64 rng(7);
  double s = 50;
  for (int t = 0; t < 15; ++t, s += 1) matcher.add_observation(corridor.observe(s, rng, 2.0, 0.9), {}, 3.0 + 0.05 * s);
  REQUIRE(matcher.last()->localized);
  const double stopped = s - 1;
  for (int t = 0; t < on; ++t, s += 1)
    matcher.add_observation(corridor.observe(s, rng, 2.0, 0.9), {}, 3.0 + 0.05 * stopped);
  return stopped;
}

// With prior_odometry_gate_m `gate_m`: where it stopped, the prior's centre by the path flown
// and the last match after standing `on` observations seeing ahead.
struct Standing {
  double stopped, along;
  int matched;
};
Standing stand_seeing_ahead(double gate_m, int on) {
  const auto corridor = test::make_corridor(290, 7);
  MatcherConfig m = config();
  m.prior_odometry_gate_m = gate_m;
  SequenceMatcher matcher(route_with_odometer(corridor, 290), m, SimilarityConfig{});
  const double stopped = localize_then_stand_seeing_ahead(matcher, corridor, on);
  return {stopped, matcher.along_track().value(), matcher.last()->index.value};
}

}  // namespace

TEST_CASE("without the gate fixes ahead of the path flown drag the prior after them", "[matcher]") {
  const Standing s = stand_seeing_ahead(0.0, 8);
  // The five fixes kept are 4-8 keyframes past the stop, each counted from the stop's reading.
  CHECK(s.matched == Approx(s.stopped + 8).margin(1));
  CHECK(s.along == Approx(s.stopped + 6.0).margin(0.5));
}

TEST_CASE("a fix more than the gate ahead of the path flown does not move the prior", "[matcher]") {
  const Standing s = stand_seeing_ahead(0.1, 8);
  // 0.1 m is 2 keyframes: the fixes 1 and 2 past the stop were kept (0.05 and 0.09 m ahead of
  // the prior then), the rest refused, so the prior sits (1 + 2) / 5 = 0.6 past the stop.
  CHECK(s.matched == Approx(s.stopped + 8).margin(1));
  CHECK(s.along == Approx(s.stopped + 0.6).margin(0.3));
}

TEST_CASE("after a window of refused fixes in a row the next is believed", "[matcher]") {
  // Refused 10 in a row, the 11th (13 past the stop) and the 22nd (24 past) were kept: with
  // 0, 1 and 2 past the stop the five fixes average (0 + 1 + 2 + 13 + 24) / 5 = 8 past it.
  const Standing s = stand_seeing_ahead(0.1, 30);
  CHECK(s.along == Approx(s.stopped + 8.0).margin(0.5));
}

TEST_CASE("the keyframe steered by is held to the path flown plus the allowed lead", "[matcher]") {
  const auto corridor = test::make_corridor(290, 7);
  SequenceMatcher matcher(route_with_odometer(corridor, 290), config(), SimilarityConfig{});
  localize_then_fly_blind(matcher, corridor, 1.0);
  const double along = matcher.along_track().value();
  // 0.5 m at 0.05 m per keyframe: 10 keyframes past the path flown.
  CHECK(matcher.held_to_path(KeyframeIndex{200}, 0.5).value == static_cast<int>(std::floor(along + 10.0)));
  // A match behind that is steered by as it is.
  const int behind = static_cast<int>(along) - 3;
  CHECK(matcher.held_to_path(KeyframeIndex{behind}, 0.5).value == behind);
}

TEST_CASE("without odometer readings the keyframe steered by is the match", "[matcher]") {
  const auto corridor = test::make_corridor(290, 7);
  SequenceMatcher matcher(std::make_shared<const Route>(corridor.teach(290)), config(), SimilarityConfig{});
  localize_then_fly_blind(matcher, corridor, 1.0);
  CHECK(matcher.held_to_path(KeyframeIndex{200}, 0.5).value == 200);
}

namespace {

// The corridor's route with odometer readings and a corner: facing 0 up to keyframe `first`, then
// turning deg_per_keyframe per keyframe to 90 degrees.
std::shared_ptr<const Route> route_with_corner(const test::Corridor& corridor, int first, double deg_per_keyframe) {
  Route route = *route_with_odometer(corridor, 290);
  for (std::size_t i = 0; i < route.keyframes.size(); ++i) {
    const double turned = std::min(90.0, deg_per_keyframe * std::max(0.0, static_cast<double>(i) - first + 1));
    route.keyframes[i].heading_rad = deg_to_rad(turned);
  }
  return std::make_shared<const Route>(std::move(route));
}

}  // namespace

TEST_CASE("the keyframe steered by is held before a turn the path flown has not reached", "[matcher]") {
  const auto corridor = test::make_corridor(290, 7);
  // The turn starts at keyframe 80, 3 degrees a keyframe: 21 degrees at keyframe 86.
  SequenceMatcher matcher(route_with_corner(corridor, 80, 3.0), config(), SimilarityConfig{});
  localize_then_fly_blind(matcher, corridor, 1.0);
  REQUIRE(matcher.along_track().value() == Approx(70).margin(2));
  // With 20 degrees allowed the last keyframe held to is 85 (18 degrees from the path's heading at 70).
  CHECK(matcher.held_before_turn(KeyframeIndex{200}, 20.0).value == 85);
  CHECK(matcher.held_before_turn(KeyframeIndex{84}, 20.0).value == 84);
  CHECK(matcher.held_before_turn(KeyframeIndex{200}, 0.0).value == 200);
}

TEST_CASE("standing at a corner's start the turn's views do not move the prior round it", "[matcher]") {
  // It stops at keyframe 64; the corner turns 10 degrees a keyframe from keyframe 66 (10 degrees
  // there, 20 at 67), and the views go on advancing for 8 observations.
  const auto corridor = test::make_corridor(290, 7);
  MatcherConfig m = config();
  m.prior_turn_gate_deg = 15.0;
  SequenceMatcher gated(route_with_corner(corridor, 66, 10.0), m, SimilarityConfig{});
  const double stopped = localize_then_stand_seeing_ahead(gated, corridor, 8);
  CHECK(gated.last()->index.value == Approx(stopped + 8).margin(1));
  // Only the fixes at 65 and 66 are kept (within 15 degrees of the path's heading at the prior):
  // the five fixes 62, 63, 64, 65, 66 put it (0 + 0 + 0 + 1 + 2) / 5 = 0.6 past the stop.
  CHECK(gated.along_track().value() == Approx(stopped + 0.6).margin(0.5));
  SequenceMatcher free(route_with_corner(corridor, 66, 10.0), config(), SimilarityConfig{});
  localize_then_stand_seeing_ahead(free, corridor, 8);
  CHECK(free.along_track().value() == Approx(stopped + 6.0).margin(0.5));
}

namespace {

// The corridor's route turning 10 degrees a keyframe from keyframe 66 (10 there, 90 at 74), its
// teach having flown 0.05 m a keyframe all along: its odometer reads that plus 0.5 m a radian.
std::shared_ptr<const Route> route_with_flown_corner(const test::Corridor& corridor) {
  Route route = *route_with_corner(corridor, 66, 10.0);
  for (std::size_t i = 0; i < route.keyframes.size(); ++i)
    route.keyframes[i].odometer_m = 0.05 * static_cast<double>(i) + 0.5 * *route.keyframes[i].heading_rad;
  return std::make_shared<const Route>(std::move(route));
}

// Localizes at 1 keyframe per observation from keyframe 50 (odometer and translation 3 m ahead of
// the teach's, no turn counted), then sees the views advance 1 keyframe per observation `on`
// more times while it flies `flying` keyframes per observation. Returns where it is.
double localize_then_see_ahead(SequenceMatcher& matcher, const test::Corridor& corridor, int on, double flying) {
  std::mt19937_64 rng(7);
  double s = 50;
  for (int t = 0; t < 15; ++t, s += 1) {
    const double flown = 3.0 + 0.05 * s;
    matcher.add_observation(corridor.observe(s, rng, 2.0, 0.9), {}, flown, flown);
  }
  REQUIRE(matcher.last()->localized);
  double at = s - 1;
  for (int t = 0; t < on; ++t, s += 1) {
    at += flying;
    const double flown = 3.0 + 0.05 * at;
    matcher.add_observation(corridor.observe(s, rng, 2.0, 0.9), {}, flown, flown);
  }
  return at;
}

MatcherConfig turn_translation(double gate_deg, bool prior = true) {
  MatcherConfig m = config();
  m.turn_translation_gate_deg = gate_deg;
  m.turn_translation_prior = prior;
  return m;
}

}  // namespace

TEST_CASE("the teach's translation is its odometer less the turn credit", "[matcher]") {
  // Standing at 64 it has flown 0.1 m since the straight leg's last fix at 62 (the next ones lie
  // within 3 keyframes of the turn): 0.1 + 0.1 m slack + 15 % of 0.1 reach keyframe 62 + 4.3.
  // Without the credit taken off the turn's first keyframe would read 0.087 m farther.
  const auto corridor = test::make_corridor(290, 7);
  SequenceMatcher matcher(route_with_flown_corner(corridor), turn_translation(5.0), SimilarityConfig{});
  const double stopped = localize_then_see_ahead(matcher, corridor, 0, 0.0);
  REQUIRE(stopped == 64);
  // 5 degrees: the turn starts at 66 (10 degrees), straight keyframes end at 62.
  CHECK(matcher.held_in_turn(KeyframeIndex{80}).value == 66);
}

TEST_CASE("yawing at a corner's start the keyframe steered by waits for the translation to the turn", "[matcher]") {
  // It stops at 64 while the views go on into the turn for 8 observations (to 72, 60 degrees):
  // the views round the corner are seen yawing, not flown to.
  const auto corridor = test::make_corridor(290, 7);
  SequenceMatcher matcher(route_with_flown_corner(corridor), turn_translation(10.0), SimilarityConfig{});
  const double stopped = localize_then_see_ahead(matcher, corridor, 8, 0.0);
  CHECK(matcher.last()->index.value == Approx(stopped + 8).margin(1));
  // 10 degrees from the anchor at 62 the turn starts past 66 (20 degrees at 67); the translation
  // reaches 66: held there.
  CHECK(matcher.held_in_turn(matcher.last()->index).value == 66);
}

TEST_CASE("flown through the corner the keyframe steered by is the match", "[matcher]") {
  const auto corridor = test::make_corridor(290, 7);
  SequenceMatcher matcher(route_with_flown_corner(corridor), turn_translation(10.0), SimilarityConfig{});
  const double at = localize_then_see_ahead(matcher, corridor, 25, 1.0);
  const KeyframeIndex matched = matcher.last()->index;
  CHECK(matched.value == Approx(at).margin(1));
  CHECK(matcher.held_in_turn(matched).value == matched.value);
}

TEST_CASE("with the turn's translation gate off the keyframe steered by is the match", "[matcher]") {
  const auto corridor = test::make_corridor(290, 7);
  SequenceMatcher matcher(route_with_flown_corner(corridor), turn_translation(0.0), SimilarityConfig{});
  localize_then_see_ahead(matcher, corridor, 8, 0.0);
  CHECK(matcher.held_in_turn(KeyframeIndex{72}).value == 72);
}

TEST_CASE("yawing at a corner's start the held fixes keep the prior short of the turn", "[matcher]") {
  const auto corridor = test::make_corridor(290, 7);
  SequenceMatcher held(route_with_flown_corner(corridor), turn_translation(10.0), SimilarityConfig{});
  const double stopped = localize_then_see_ahead(held, corridor, 8, 0.0);
  SequenceMatcher free(route_with_flown_corner(corridor), turn_translation(10.0, false), SimilarityConfig{});
  localize_then_see_ahead(free, corridor, 8, 0.0);
  // The last five fixes (68-72) held to 66 put the prior there by the path flown (standing: no
  // more path), counted as matched they put it at their mean, 70.
  CHECK(held.along_track().value() == Approx(66).margin(0.5));
  CHECK(free.along_track().value() == Approx(stopped + 6).margin(0.5));
}

namespace {

// One object of class 1 between image columns x1 and x2 (rows 200-260).
Scene one_box(double x1, double x2) {
  Scene s;
  s.objects.push_back({1, "chair", Box{static_cast<float>(x1), 200.0f, static_cast<float>(x2), 260.0f}, 0.9f});
  return s;
}

// The first observation's cells at keyframes 0, 1, 2 of a hand-built corner. A 640-px camera of
// 90 deg (focal 320 px): an object seen at bearings 0..16 deg right of the axis spans
// 320..320 + 320 tan 16 deg. Keyframe 0, taught facing 0, saw it at -16..0 deg (the view from
// there facing 16 deg left); keyframe 1, taught facing 16 deg as the drone does, 20 % of its
// width farther right (overlap 0.8: Dice 0.8 with alpha 1); keyframe 2, taught facing 13 deg,
// where keyframe 0 saw it (touching the view's box: Dice 0).
std::vector<float> corner_cells(double min_deg) {
  const double w = 320.0 * std::tan(deg_to_rad(16.0));
  Route route;
  route.camera = {640, 480};
  route.keyframes = {test::keyframe(one_box(320.0 - w, 320.0), 0.0, 0.0),
                     test::keyframe(one_box(320.0 + 0.2 * w, 320.0 + 1.2 * w), 0.2, deg_to_rad(16.0)),
                     test::keyframe(one_box(320.0 - w, 320.0), 0.4, deg_to_rad(13.0))};
  MatcherConfig m = config();
  m.score_turned_min_deg = min_deg;
  m.score_turned_bucket_deg = 2.0;
  SequenceMatcher matcher(std::make_shared<const Route>(std::move(route)), m, SimilarityConfig{1.0f},
                          CameraLens{90.0, 0.0});
  matcher.add_observation(one_box(320.0, 320.0 + w), deg_to_rad(16.0));
  return matcher.heatmap().values;
}

}  // namespace

TEST_CASE("a keyframe taught facing another way scores the view turned to its heading", "[matcher]") {
  // Turned 16 deg back to keyframe 0's heading the view's box is keyframe 0's: Dice 1.
  const auto cells = corner_cells(5.0);
  REQUIRE(cells.size() == 3);
  CHECK(cells[0] == Approx(1.0).margin(1e-4));
  CHECK(cells[1] == Approx(0.8).margin(1e-4));  // taught facing as the drone: scored as seen
  CHECK(cells[2] == 0.0f);                      // 3 deg off, under the 5 deg threshold: as seen
}

TEST_CASE("with the turned scoring off every keyframe scores the view as seen", "[matcher]") {
  const auto cells = corner_cells(0.0);
  REQUIRE(cells.size() == 3);
  CHECK(cells[0] == 0.0f);  // the boxes only touch
  CHECK(cells[1] == Approx(0.8).margin(1e-4));
  CHECK(cells[2] == 0.0f);
}
