// Multi-experience repeat: the cells read a keyframe's best scene of the teach and its
// experiences; a repeat's matches align an experience to the taught keyframes.

#include <catch2/catch.hpp>

#include <memory>
#include <random>
#include <stdexcept>

#include "detail/experience_index.hpp"
#include "detail/scene_index.hpp"
#include "semvtr/core/experience.hpp"
#include "semvtr/core/sequence_matcher.hpp"
#include "synthetic.hpp"

using namespace semvtr;

namespace {

Detection chair(float x1, float y1) {
  Detection d;
  d.class_id = 56;
  d.class_name = "chair";
  d.box = {x1, y1, x1 + 10, y1 + 10};
  d.confidence = 0.9f;
  return d;
}

Keyframe keyframe_with(std::vector<Detection> objects) {
  Keyframe k;
  k.scene.objects = std::move(objects);
  return k;
}

Scene scene_of(std::vector<Detection> objects) { return Scene{std::move(objects)}; }

SimilarityConfig similarity() {
  SimilarityConfig s;
  s.alpha = 3.0f;
  return s;
}

// Keyframe 0: a chair at (0, 0) in the teach, moved to (200, 0) in the experience; keyframe 1
// empty in the experience (the repeat matched nothing there); keyframe 2 the same in both.
Route moved_chair_route() {
  Route r;
  r.camera = {856, 480};
  r.keyframes = {keyframe_with({chair(0, 0)}), keyframe_with({chair(0, 0)}), keyframe_with({chair(400, 0)})};
  Experience e;
  e.id = "day-1";
  e.keyframes = {keyframe_with({chair(200, 0)}), Keyframe{}, keyframe_with({chair(400, 0)})};
  r.experiences.push_back(e);
  return r;
}

}  // namespace

TEST_CASE("a keyframe scores an observation by its experience's scene when that fits better", "[experience]") {
  const Route route = moved_chair_route();
  const detail::ExperienceIndex index(route, similarity(), 0.1);
  // The chair where the experience saw it: 1 there; the taught box, 190 px away grown 3x to 30
  // px, does not overlap it.
  const detail::SparseColumn col = index.score(scene_of({chair(200, 0)}), 0, 3, std::nullopt, 0);
  REQUIRE(col.index == std::vector<std::int32_t>{0});
  CHECK(col.score[0] == Approx(1.0));
  CHECK(col.experience_at(0) == 0);
}

TEST_CASE("the teach is always read: a keyframe the experience missed keeps its taught score", "[experience]") {
  const Route route = moved_chair_route();
  const detail::ExperienceIndex index(route, similarity(), 0.1);
  // 5 px right of the taught chair: grown boxes [-10, 20] and [-5, 25] overlap 25 x 30 px, Dice
  // 2 * 750 / (900 + 900) = 0.8333 at keyframes 0 and 1; the experience's chair at 200 scores 0.
  const detail::SparseColumn col = index.score(scene_of({chair(5, 0)}), 0, 3, std::nullopt, 0);
  REQUIRE(col.index == std::vector<std::int32_t>{0, 1});
  CHECK(col.score[0] == Approx(2.0 * 750 / 1800));
  CHECK(col.score[1] == Approx(2.0 * 750 / 1800));
  CHECK(col.experience_at(0) == -1);
  CHECK(col.experience_at(1) == -1);
}

TEST_CASE("on a tie the teach is named", "[experience]") {
  const Route route = moved_chair_route();
  const detail::ExperienceIndex index(route, similarity(), 0.1);
  const detail::SparseColumn col = index.score(scene_of({chair(400, 0)}), 0, 3, std::nullopt, 0);
  REQUIRE(col.index == std::vector<std::int32_t>{2});
  CHECK(col.score[0] == Approx(1.0));
  CHECK(col.experience_at(2) == -1);
}

TEST_CASE("without experiences the cells are the teach's, to the bit", "[experience]") {
  const auto corridor = test::make_corridor(300, 31, 3);
  const Route route = corridor.teach(300);
  const detail::SceneIndex taught(route, similarity(), 0.1);
  const detail::ExperienceIndex index(route, similarity(), 0.1);
  std::mt19937_64 rng(4);
  for (double s : {10.0, 150.5, 280.0}) {
    const Scene scene = corridor.observe(s, rng, 3.0, 0.9);
    const detail::SparseColumn a = taught.score(scene, 0, 300, std::nullopt, 0);
    const detail::SparseColumn b = index.score(scene, 0, 300, std::nullopt, 0);
    CHECK(a.index == b.index);
    CHECK(a.score == b.score);
    CHECK(b.source.empty());
  }
}

TEST_CASE("an experience of another length than its route is refused", "[experience]") {
  Route route = moved_chair_route();
  route.experiences[0].keyframes.pop_back();
  CHECK_THROWS_AS(detail::ExperienceIndex(route, similarity(), 0.1), std::invalid_argument);
}

TEST_CASE("a place changed since the teach relocalizes on its experience, and the match names it", "[experience]") {
  const auto corridor = test::make_corridor(120, 9);
  Route route = corridor.teach(120);
  // The experience: every object 300 px to the right of where it was taught, beyond the grown
  // boxes' reach, so the teach scores none of what is seen now.
  Experience moved;
  moved.id = "moved";
  for (Keyframe k : route.keyframes) {
    for (Detection& d : k.scene.objects) d.box.x1 += 300, d.box.x2 += 300;
    moved.keyframes.push_back(k);
  }
  MatcherConfig m;
  m.window = 10;
  SequenceMatcher teach_only(std::make_shared<const Route>(route), m, similarity());
  route.experiences.push_back(moved);
  SequenceMatcher with_experience(std::make_shared<const Route>(route), m, similarity());
  MatchResult a, b;
  for (int k = 40; k < 60; ++k) {
    a = teach_only.add_observation(moved.keyframes[static_cast<std::size_t>(k)].scene);
    b = with_experience.add_observation(moved.keyframes[static_cast<std::size_t>(k)].scene);
  }
  CHECK_FALSE(a.localized);
  REQUIRE(b.localized);
  CHECK(b.index.value == 59);
  CHECK(b.experience == 0);
}

TEST_CASE("a repeat's matches align its observations to the taught keyframes, the middle one kept", "[experience]") {
  ExperienceRecorder recorder(4);
  recorder.add({1}, scene_of({chair(0, 0)}), 1.0);
  recorder.add({1}, scene_of({chair(1, 0)}), 2.0);
  recorder.add({1}, scene_of({chair(2, 0)}), 3.0);
  recorder.add({3}, scene_of({chair(3, 0)}), 4.0, 0.5);
  recorder.add({3}, Scene{}, 5.0);                  // nothing seen: nothing to remember
  recorder.add({7}, scene_of({chair(3, 0)}), 6.0);  // beyond the route
  const Experience e = recorder.experience();
  REQUIRE(e.keyframes.size() == 4);
  CHECK(recorder.matched() == 2);
  CHECK(e.keyframes[0].scene.objects.empty());
  CHECK(e.keyframes[1].timestamp_s == 2.0);
  CHECK(e.keyframes[1].scene == scene_of({chair(1, 0)}));
  CHECK(e.keyframes[2].scene.objects.empty());
  CHECK(e.keyframes[3].timestamp_s == 4.0);
  CHECK(e.keyframes[3].heading_rad == 0.5);
}

// Four taught keyframes 40 px apart, one chair each: grown by alpha 3 their boxes do not touch.
Route four_chairs() {
  Route r;
  for (float x : {0.0f, 40.0f, 80.0f, 120.0f}) r.keyframes.push_back(keyframe_with({chair(x, 0)}));
  return r;
}

TEST_CASE("aligned to the teach an observation moves to the taught keyframe it matches best within the radius",
          "[experience]") {
  ExperienceRecorder recorder(4);
  Detection cup = chair(200, 50);
  cup.class_id = 41, cup.class_name = "cup";              // not taught: moved as the chair is
  recorder.add({1}, scene_of({chair(84, 2), cup}), 1.0);  // matched at 1, the teach's keyframe 2
  const Experience e = recorder.experience(four_chairs(), similarity(), 1, true);
  CHECK(e.keyframes[1].scene.objects.empty());
  REQUIRE(e.keyframes[2].scene.objects.size() == 2);
  CHECK(e.keyframes[2].scene.objects[0].box == Box{80, 0, 90, 10});  // the chair's shift: -4, -2 px
  CHECK(e.keyframes[2].scene.objects[1].box == Box{196, 48, 206, 58});
  const Experience unshifted = recorder.experience(four_chairs(), similarity(), 1, false);
  CHECK(unshifted.keyframes[2].scene == scene_of({chair(84, 2), cup}));
}

TEST_CASE("an observation the teach scores nowhere near its match stays where it was matched, unmoved",
          "[experience]") {
  ExperienceRecorder recorder(4);
  recorder.add({1}, scene_of({chair(124, 0)}), 1.0);  // the teach's keyframe 3: beyond radius 1
  const Experience e = recorder.experience(four_chairs(), similarity(), 1, true);
  CHECK(e.keyframes[1].scene == scene_of({chair(124, 0)}));
  CHECK(recorder.experience(four_chairs(), similarity(), 0, true) == recorder.experience());
}

TEST_CASE("only new localized observations are kept, each a win for the scene that matched", "[experience]") {
  ExperienceRecorder recorder(3, 2);
  RepeatStep step;
  step.scene = scene_of({chair(0, 0)});
  step.observation = true;
  step.match = MatchResult{};
  step.match->index = {2};
  step.match->experience = 1;
  recorder.observe(1.0, step);  // not localized
  step.match->localized = true;
  step.observation = false;
  recorder.observe(2.0, step);  // the match held from an earlier frame
  step.observation = true;
  recorder.observe(3.0, step);
  step.match->experience = -1;  // the teach matched
  recorder.observe(4.0, step);
  CHECK(recorder.matched() == 1);
  CHECK(recorder.experience().keyframes[2].timestamp_s == 3.0);  // middle of 3.0 and 4.0: the first
  CHECK(recorder.wins() == std::vector<std::int64_t>{0, 1});
}

TEST_CASE("a selection reads followed experiences everywhere, probed ones only in the probe", "[experience]") {
  // Three keyframes, the chair at 0, 100 and 200 px; experience A shows it 300 px right of the
  // teach, B 600 px right: the view of A's keyframe 0 scores only A's scene there.
  Route route;
  route.camera = {856, 480};
  Experience a, b;
  for (float x : {0.0f, 100.0f, 200.0f}) {
    route.keyframes.push_back(keyframe_with({chair(x, 0)}));
    a.keyframes.push_back(keyframe_with({chair(x + 300, 0)}));
    b.keyframes.push_back(keyframe_with({chair(x + 600, 0)}));
  }
  route.experiences = {a, b};
  const detail::ExperienceIndex index(route, similarity(), 0.1);
  const Scene seen_by_a = scene_of({chair(300, 0)});  // A's keyframe 0, the teach's keyframe 3 (none)
  const Scene seen_by_b_at_2 = scene_of({chair(800, 0)});
  detail::ExperienceSelection only_b_probed;
  only_b_probed.every = false;
  only_b_probed.probed = {1};
  only_b_probed.probe_lo = 2, only_b_probed.probe_hi = 3;
  std::vector<float> best;
  // A is neither followed nor probed: nothing scores its view.
  CHECK(index.score(seen_by_a, 0, 3, std::nullopt, 0, only_b_probed, &best).index.empty());
  CHECK(best == std::vector<float>{-1.0f, 0.0f});  // B was scored in the probe and matched nothing
  // B is probed at keyframe 2: its view scores there, and B's best there is 1.
  const detail::SparseColumn col = index.score(seen_by_b_at_2, 0, 3, std::nullopt, 0, only_b_probed, &best);
  REQUIRE(col.index == std::vector<std::int32_t>{2});
  CHECK(col.experience_at(2) == 1);
  CHECK(best == std::vector<float>{-1.0f, 1.0f});
  // Probed outside its probe: nothing.
  only_b_probed.probe_lo = 0, only_b_probed.probe_hi = 2;
  CHECK(index.score(seen_by_b_at_2, 0, 3, std::nullopt, 0, only_b_probed).index.empty());
  // A followed: its view scores at keyframe 0 wherever the probe is.
  detail::ExperienceSelection a_followed = only_b_probed;
  a_followed.followed = {0};
  const detail::SparseColumn by_a = index.score(seen_by_a, 0, 3, std::nullopt, 0, a_followed);
  REQUIRE(by_a.index == std::vector<std::int32_t>{0});
  CHECK(by_a.experience_at(0) == 0);
}

TEST_CASE("an experience both followed and probed is read everywhere, and one the route has not is ignored",
          "[experience]") {
  // The chair 300 px right of the teach in experience A at keyframes 0-2; A is followed and
  // probed (at keyframe 2 only), experience 7 does not exist: A's view at keyframe 0 scores.
  Route route;
  route.camera = {856, 480};
  Experience a;
  for (float x : {0.0f, 100.0f, 200.0f}) {
    route.keyframes.push_back(keyframe_with({chair(x, 0)}));
    a.keyframes.push_back(keyframe_with({chair(x + 300, 0)}));
  }
  route.experiences = {a};
  const detail::ExperienceIndex index(route, similarity(), 0.1);
  detail::ExperienceSelection both;
  both.every = false;
  both.followed = {0};
  both.probed = {0, 7, -1};
  both.probe_lo = 2, both.probe_hi = 3;
  std::vector<float> best;
  const detail::SparseColumn col = index.score(scene_of({chair(300, 0)}), 0, 3, std::nullopt, 0, both, &best);
  REQUIRE(col.index == std::vector<std::int32_t>{0});
  CHECK(col.experience_at(0) == 0);
  CHECK(best == std::vector<float>{0.0f});  // scored in the probe (keyframe 2), nothing there
}

namespace {

// The corridor's route with experiences: `moved[e]` px to the right of the teach for experience
// e (0: the teach seen again), over keyframes [from, to) (the teach's scenes elsewhere).
Route with_moved_experiences(const test::Corridor& corridor, int keyframes, const std::vector<float>& moved,
                             int from = 0, int to = 1 << 30) {
  Route route = corridor.teach(keyframes);
  for (std::size_t e = 0; e < moved.size(); ++e) {
    Experience x;
    x.id = "e" + std::to_string(e);
    for (int k = 0; k < keyframes; ++k) {
      Keyframe kf = route.keyframes[static_cast<std::size_t>(k)];
      if (k >= from && k < to)
        for (Detection& d : kf.scene.objects) d.box.x1 += moved[e], d.box.x2 += moved[e];
      x.keyframes.push_back(kf);
    }
    route.experiences.push_back(std::move(x));
  }
  return route;
}

// Views of keyframes [from, to) of an experience, one per observation.
std::vector<MatchResult> fly(SequenceMatcher& matcher, const Experience& seen, int from, int to) {
  std::vector<MatchResult> out;
  for (int k = from; k < to; ++k)
    out.push_back(matcher.add_observation(seen.keyframes[static_cast<std::size_t>(k)].scene));
  return out;
}

}  // namespace

TEST_CASE("once localized the matcher follows the experience that fits, and names it", "[experience]") {
  const auto corridor = test::make_corridor(150, 9);
  // Four experiences moved 300, 450, 600 and 750 px: only the third shows the place as seen.
  const Route route = with_moved_experiences(corridor, 150, {300, 450, 600, 750});
  SequenceMatcher matcher(std::make_shared<const Route>(route), MatcherConfig{}, similarity());
  const std::vector<MatchResult> flown = fly(matcher, route.experiences[2], 20, 100);
  for (std::size_t t = 30; t < flown.size(); ++t) {  // localized by then, and local
    INFO("observation " << t);
    REQUIRE(flown[t].localized);
    CHECK(flown[t].local);
    CHECK(flown[t].index.value == 20 + static_cast<int>(t));
    CHECK(flown[t].experience == 2);
  }
}

TEST_CASE("where another experience fits better, the probe finds it and the matcher follows it", "[experience]") {
  const auto corridor = test::make_corridor(200, 9);
  // Before keyframe 100 the place is as taught (and as experiences 0 and 2 saw it); from 100 on
  // every object is 300 px right of where it was taught, as only experience 1 saw it (0 is the
  // teach again, 2 saw them 600 px right).
  Route route = with_moved_experiences(corridor, 200, {0, 300, 600}, 100, 200);
  for (int k = 0; k < 100; ++k)
    for (Detection& d : route.experiences[1].keyframes[static_cast<std::size_t>(k)].scene.objects)
      d.box.x1 += 300, d.box.x2 += 300;
  Experience seen = route.experiences[0];
  for (int k = 100; k < 200; ++k)
    seen.keyframes[static_cast<std::size_t>(k)] = route.experiences[1].keyframes[static_cast<std::size_t>(k)];
  SequenceMatcher matcher(std::make_shared<const Route>(route), MatcherConfig{}, similarity());
  const std::vector<MatchResult> flown = fly(matcher, seen, 50, 180);
  int lost = 0;
  for (std::size_t t = 10; t < flown.size(); ++t) {
    INFO("keyframe " << 50 + t);
    if (!flown[t].localized) {
      ++lost;
      continue;
    }
    CHECK(flown[t].index.value == 50 + static_cast<int>(t));
    if (50 + t >= 110) CHECK(flown[t].experience == 1);  // within 10 observations of the change
  }
  CHECK(lost <= 3);
}

TEST_CASE("following one experience localizes where reading all of them does", "[experience]") {
  // Ten experiences of the corridor, each the teach seen again with its boxes jittered 3 px.
  const auto corridor = test::make_corridor(290, 42, 50);
  Route route = corridor.teach(290);
  std::mt19937_64 rng(11);
  for (int e = 0; e < 10; ++e) {
    Experience x;
    x.keyframes.resize(route.size());
    for (std::size_t k = 0; k < route.size(); ++k)
      x.keyframes[k].scene = corridor.observe(static_cast<double>(k), rng, 3.0, 0.9);
    route.experiences.push_back(std::move(x));
  }
  const auto shared = std::make_shared<const Route>(std::move(route));
  MatcherConfig all;
  all.experiences_followed = 0;
  SequenceMatcher followed(shared, MatcherConfig{}, similarity()), exact(shared, all, similarity());
  std::mt19937_64 flight(7);
  int same = 0, localized = 0;
  for (int t = 0; t < 200; ++t) {
    const Scene view = corridor.observe(40 + 0.9 * t, flight, 2.0, 0.9);
    const MatchResult a = followed.add_observation(view), b = exact.add_observation(view);
    CHECK(a.localized == b.localized);
    localized += b.localized ? 1 : 0;
    same += a.localized && b.localized && std::abs(a.index.value - b.index.value) <= 1 ? 1 : 0;
  }
  CHECK(localized >= 180);
  CHECK(same == localized);
}
