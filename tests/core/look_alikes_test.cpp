#include <catch2/catch.hpp>

#include <vector>

#include "keyframes.hpp"
#include "semvtr/core/look_alikes.hpp"

using namespace semvtr;

namespace {

constexpr int kChair = 56, kKite = 33, kVase = 75;

Scene objects(const std::vector<int>& classes) {
  Scene s;
  for (int c : classes) s.objects.push_back({c, "", {10, 10, 20, 20}, 0.9f});
  return s;
}

// Keyframes 0-4 see two kites and a vase, 5-9 one kite and the vase (a network missing one of two
// look-alike pictures near a route's end); with odometer readings 0.1 m apart when `odometer`.
Route end_with_two_kites(bool odometer) {
  Route r;
  for (int i = 0; i < 10; ++i) {
    r.keyframes.push_back(
        test::keyframe(objects(i < 5 ? std::vector{kKite, kVase, kKite} : std::vector{kVase, kKite}), i * 0.2));
    if (odometer) r.keyframes.back().odometer_m = 0.1 * i;
  }
  return r;
}

}  // namespace

TEST_CASE("look-alikes: a class seen twice in a keyframe marks the keyframes within reach of path", "[look_alikes]") {
  // Keyframe 4 (0.4 m) is the last with two kites; 0.25 m of reach takes in 0.65 m, keyframe 6.
  const auto classes = look_alike_classes(end_with_two_kites(true), {.reach_m = 0.25, .reach_keyframes = 100});
  REQUIRE(classes.size() == 10);
  for (int i = 0; i <= 6; ++i) CHECK(classes[static_cast<std::size_t>(i)] == std::vector{kKite});
  for (int i = 7; i < 10; ++i) CHECK(classes[static_cast<std::size_t>(i)].empty());
}

TEST_CASE("look-alikes: without odometer readings the reach counts keyframes", "[look_alikes]") {
  const auto classes = look_alike_classes(end_with_two_kites(false), {.reach_m = 100, .reach_keyframes = 3});
  REQUIRE(classes.size() == 10);
  CHECK(classes[7] == std::vector{kKite});  // 3 keyframes after keyframe 4
  CHECK(classes[8].empty());
}

TEST_CASE("look-alikes: one of each class in every keyframe is none", "[look_alikes]") {
  Route r;
  for (int i = 0; i < 5; ++i) r.keyframes.push_back(test::keyframe(objects({kChair, kKite, kVase}), i * 0.2));
  for (const auto& c : look_alike_classes(r)) CHECK(c.empty());
  CHECK(look_alike_classes(Route{}).empty());
}

TEST_CASE("look-alikes: several classes near a keyframe come ascending and once each", "[look_alikes]") {
  Route r;
  r.keyframes.push_back(test::keyframe(objects({kVase, kVase, kVase}), 0.0));
  r.keyframes.push_back(test::keyframe(objects({kKite}), 0.2));
  r.keyframes.push_back(test::keyframe(objects({kChair, kVase, kChair, kVase}), 0.4));
  const auto classes = look_alike_classes(r, {.reach_m = 1, .reach_keyframes = 1});
  REQUIRE(classes.size() == 3);
  CHECK(classes[0] == std::vector{kVase});
  CHECK(classes[1] == std::vector{kChair, kVase});
  CHECK(classes[2] == std::vector{kChair, kVase});
}
