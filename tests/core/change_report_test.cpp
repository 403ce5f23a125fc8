#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "semvtr/core/change_report.hpp"
#include "semvtr/core/json_reader.hpp"

using namespace semvtr;

namespace {

constexpr int kChair = 56, kBottle = 39, kCup = 41, kTv = 62;

// A w x h box of `class_id` centred at (x, y).
Detection object(int class_id, float x, float y, float w = 40, float h = 40) {
  return {class_id, "c" + std::to_string(class_id), {x - w / 2, y - h / 2, x + w / 2, y + h / 2}, 0.9f};
}

// The taught scene of every keyframe: a chair, a bottle and a cup 200 px apart on a 640 x 480
// image (nothing of one class near another).
std::vector<Detection> taught_scene() {
  return {object(kChair, 100, 200), object(kBottle, 300, 200, 20, 40), object(kCup, 500, 200)};
}

Route route_of(int keyframes, const std::vector<Detection>& scene = taught_scene()) {
  Route r;
  r.camera = {640, 480};
  for (int k = 0; k < keyframes; ++k) {
    Keyframe kf;
    kf.timestamp_s = 0.18 * k;
    kf.scene.objects = scene;
    r.keyframes.push_back(kf);
  }
  return r;
}

// One localized tick per keyframe first..last, each seeing `scene`.
std::vector<ChangeTick> ticks_at(int first, int last, const std::vector<Detection>& scene) {
  std::vector<ChangeTick> ticks;
  for (int k = first; k <= last; ++k) ticks.push_back({0.2 * k, KeyframeIndex{k}, scene, std::nullopt, std::nullopt});
  return ticks;
}

std::vector<Detection> without(std::vector<Detection> scene, int class_id) {
  std::erase_if(scene, [&](const Detection& d) { return d.class_id == class_id; });
  return scene;
}

std::vector<Detection> moved(std::vector<Detection> scene, int class_id, float dx, float dy = 0, float grow = 1) {
  for (Detection& d : scene)
    if (d.class_id == class_id) {
      const float cx = d.box.center_x() + dx, cy = d.box.center_y() + dy;
      const float w = d.box.width() * grow / 2, h = d.box.height() * grow / 2;
      d.box = {cx - w, cy - h, cx + w, cy + h};
    }
  return scene;
}

const TaughtObject& of_class(const ChangeReport& r, int class_id) {
  for (const TaughtObject& o : r.objects)
    if (o.class_id == class_id) return o;
  FAIL("no taught object of class " << class_id);
  throw 0;
}

}  // namespace

TEST_CASE("taught objects: one class's boxes along consecutive keyframes are one object", "[change_report]") {
  const TaughtTracks t = taught_tracks(route_of(20));
  REQUIRE(t.objects.size() == 3);
  CHECK(t.objects[0].first == 0);
  CHECK(t.objects[0].last == 19);
  CHECK(t.objects[0].keyframes == 20);
  CHECK(t.object_of[7] == std::vector<int>{0, 1, 2});
}

TEST_CASE("taught objects: a gap of track_gap_keyframes (5) keyframes joins, one more splits", "[change_report]") {
  for (const auto& [gap, objects] : {std::pair{5, 1u}, std::pair{6, 2u}}) {
    Route r = route_of(20, {object(kChair, 100, 200)});
    for (int k = 8; k < 8 + gap; ++k) r.keyframes[k].scene.objects.clear();
    CHECK(taught_tracks(r).objects.size() == objects);
  }
}

TEST_CASE("taught objects: a box seen in fewer than min_track_keyframes (5) keyframes is none", "[change_report]") {
  Route r = route_of(20, {object(kChair, 100, 200)});
  for (int k = 0; k < 4; ++k) r.keyframes[k].scene.objects.push_back(object(kTv, 400, 300));
  const TaughtTracks t = taught_tracks(r);
  REQUIRE(t.objects.size() == 1);
  CHECK(t.objects[0].class_id == kChair);
  CHECK(t.object_of[2] == std::vector<int>{0, -1});
}

TEST_CASE("taught objects: two chairs far apart in one keyframe are two objects", "[change_report]") {
  const TaughtTracks t = taught_tracks(route_of(10, {object(kChair, 100, 200), object(kChair, 500, 200)}));
  CHECK(t.objects.size() == 2);
}

TEST_CASE("change report: a repeat that sees every taught box where taught reports each as taught", "[change_report]") {
  const ChangeReport r = change_report(route_of(20), ticks_at(0, 19, taught_scene()));
  CHECK(r.ticks == 20);
  CHECK(r.count(ObjectChange::as_taught) == 3);
  CHECK(r.new_objects.empty());
  for (const TaughtObject& o : r.objects) {
    CHECK(o.expected == 20);
    CHECK(o.as_taught == 20);
    CHECK(o.displaced == 0);
  }
}

TEST_CASE("change report: a taught object not seen while flying past it is missing", "[change_report]") {
  const ChangeReport r = change_report(route_of(20), ticks_at(0, 19, without(taught_scene(), kBottle)));
  const TaughtObject& bottle = of_class(r, kBottle);
  CHECK(bottle.change == ObjectChange::missing);
  CHECK(bottle.expected == 20);
  CHECK(bottle.as_taught == 0);
  CHECK(r.count(ObjectChange::as_taught) == 2);
}

TEST_CASE("change report: seen in fewer than missing_seen_share (0.2) of its ticks is missing, in that share not",
          "[change_report]") {
  for (const auto& [seen, change] : {std::pair{3, ObjectChange::missing}, std::pair{4, ObjectChange::as_taught}}) {
    std::vector<ChangeTick> ticks = ticks_at(0, seen - 1, taught_scene());
    for (const ChangeTick& t : ticks_at(seen, 19, without(taught_scene(), kBottle))) ticks.push_back(t);
    CHECK(of_class(change_report(route_of(20), ticks), kBottle).change == change);  // 4 = 0.2 x 20
  }
}

TEST_CASE("change report: one object off its taught place by 1.5 box widths is displaced", "[change_report]") {
  const ChangeReport r = change_report(route_of(20), ticks_at(0, 19, moved(taught_scene(), kChair, 60)));
  const TaughtObject& chair = of_class(r, kChair);
  CHECK(chair.change == ObjectChange::displaced);
  CHECK(chair.displaced == 20);
  CHECK(chair.offset == Approx(1.5));  // 60 px / 40 px
  CHECK(chair.scale == Approx(1.0));
  CHECK(of_class(r, kCup).change == ObjectChange::as_taught);
}

TEST_CASE("change report: every box shifted alike is the repeat off the path, not displaced objects",
          "[change_report]") {
  std::vector<Detection> scene = taught_scene();
  for (int c : {kChair, kBottle, kCup}) scene = moved(scene, c, 60);
  CHECK(change_report(route_of(20), ticks_at(0, 19, scene)).count(ObjectChange::as_taught) == 3);
  ChangeReport::Config no_shift;
  no_shift.shift_min_pairs = 0;
  CHECK(change_report(route_of(20), ticks_at(0, 19, scene), no_shift).count(ObjectChange::displaced) == 3);
}

TEST_CASE("change report: a box twice the taught size is displaced, 1.2 times is as taught", "[change_report]") {
  CHECK(of_class(change_report(route_of(20), ticks_at(0, 19, moved(taught_scene(), kChair, 0, 0, 2.0f))), kChair)
            .change == ObjectChange::displaced);
  CHECK(of_class(change_report(route_of(20), ticks_at(0, 19, moved(taught_scene(), kChair, 0, 0, 1.2f))), kChair)
            .change == ObjectChange::as_taught);
}

TEST_CASE("change report: an object farther than the near gate is missing and a new object there", "[change_report]") {
  // near gate: 3 x 40 px + 0.15 x 640 px = 216 px; 220 px is beyond it.
  const ChangeReport r = change_report(route_of(20), ticks_at(0, 19, moved(taught_scene(), kChair, 0, 220)));
  CHECK(of_class(r, kChair).change == ObjectChange::missing);
  REQUIRE(r.new_objects.size() == 1);
  CHECK(r.new_objects[0].class_id == kChair);
  CHECK(r.new_objects[0].first == 0);
  CHECK(r.new_objects[0].last == 19);
  CHECK(r.new_objects[0].ticks == 20);
}

TEST_CASE("change report: a new object must persist min_new_ticks (5) ticks, and a one-frame false positive is none",
          "[change_report]") {
  for (const auto& [ticks_seen, news] : {std::pair{1, 0u}, std::pair{4, 0u}, std::pair{5, 1u}}) {
    std::vector<ChangeTick> ticks = ticks_at(0, 19, taught_scene());
    for (int k = 10; k < 10 + ticks_seen; ++k) ticks[k].detections.push_back(object(kTv, 400, 400));
    const ChangeReport r = change_report(route_of(20), ticks);
    REQUIRE(r.new_objects.size() == news);
    if (news) {
      CHECK(r.new_objects[0].first == 10);
      CHECK(r.new_objects[0].last == 14);
    }
  }
}

TEST_CASE("change report: an object whose keyframes the repeat did not reach is not viewed", "[change_report]") {
  Route r = route_of(20);
  for (int k = 0; k < 11; ++k)
    std::erase_if(r.keyframes[k].scene.objects, [](const Detection& d) { return d.class_id == kCup; });
  // The cup spans 11..19; with keyframe_slack 2 only the tick at 9 expects it: 1 < min_expected_ticks (4).
  const ChangeReport report = change_report(r, ticks_at(0, 9, without(taught_scene(), kCup)));
  CHECK(of_class(report, kCup).expected == 1);
  CHECK(of_class(report, kCup).change == ObjectChange::not_viewed);
}

TEST_CASE("change report: stretches count the repeat's ticks and each object's verdict where it was taught",
          "[change_report]") {
  Route r = route_of(20);
  for (int k = 10; k < 20; ++k) r.keyframes[k].scene.objects.pop_back();  // the cup: keyframes 0..9 only
  ChangeReport::Config c;
  c.stretch_keyframes = 10;
  const ChangeReport report = change_report(r, ticks_at(0, 14, without(taught_scene(), kBottle)), c);
  REQUIRE(report.stretches.size() == 2);
  CHECK(report.stretches[0].first == 0);
  CHECK(report.stretches[0].last == 9);
  CHECK(report.stretches[0].ticks == 10);
  CHECK(report.stretches[1].ticks == 5);
  CHECK(report.stretches[0].as_taught == 2);  // chair, cup
  CHECK(report.stretches[0].missing == 1);    // bottle
  CHECK(report.stretches[1].as_taught == 1);
  CHECK(report.stretches[1].missing == 1);
  CHECK(report.stretches[1].objects.size() == 2);
}

TEST_CASE("change report: ticks matched outside the route are counted and ignored", "[change_report]") {
  std::vector<ChangeTick> ticks = ticks_at(0, 19, taught_scene());
  ticks.push_back({9, KeyframeIndex{20}, taught_scene(), std::nullopt, std::nullopt});
  ticks.push_back({9, KeyframeIndex{-1}, taught_scene(), std::nullopt, std::nullopt});
  const ChangeReport r = change_report(route_of(20), ticks);
  CHECK(r.ticks == 20);
  CHECK(r.ignored_ticks == 2);
}

TEST_CASE("change report: a tick 0.3 m above its keyframe's altitude or turned 20 degrees from it is not read",
          "[change_report]") {
  Route r = route_of(20);
  for (Keyframe& kf : r.keyframes) {
    kf.altitude_m = 1.5;
    kf.heading_rad = 0.0;
  }
  std::vector<ChangeTick> ticks = ticks_at(0, 19, without(taught_scene(), kBottle));  // would make it missing
  for (int k = 0; k < 10; ++k) ticks[k].altitude_m = 1.8;                             // > max_altitude_diff_m 0.2
  for (int k = 10; k < 20; ++k) ticks[k].heading_rad = 0.35;  // 20 degrees > max_heading_diff_deg 15
  const ChangeReport report = change_report(r, ticks);
  CHECK(report.ticks == 0);
  CHECK(report.unlike_ticks == 20);
  CHECK(of_class(report, kBottle).change == ObjectChange::not_viewed);
  ticks[3].altitude_m = 1.6;  // within 0.2 m
  CHECK(change_report(r, ticks).ticks == 1);
}

TEST_CASE("change report: a box as taught one keyframe on is where taught (the match wobbles by keyframe_slack 2)",
          "[change_report]") {
  Route r;
  r.camera = {640, 480};
  for (int k = 0; k < 20; ++k) {  // a 40 px chair moving 10 px right a keyframe
    Keyframe kf;
    kf.scene.objects = {object(kChair, 100.0f + 10 * k, 200)};
    r.keyframes.push_back(kf);
  }
  std::vector<ChangeTick> ticks;
  for (int k = 0; k < 18; ++k)  // seen as at keyframe k + 2 while matched to k: 20 px = 0.5 box off k's
    ticks.push_back({0.2 * k, KeyframeIndex{k}, {r.keyframes[k + 2].scene.objects[0]}, std::nullopt, std::nullopt});
  CHECK(of_class(change_report(r, ticks), kChair).change == ObjectChange::as_taught);
  ChangeReport::Config exact;
  exact.keyframe_slack = 0;
  exact.place_offset = 0.3;
  CHECK(of_class(change_report(r, ticks, exact), kChair).change == ObjectChange::displaced);
}

TEST_CASE("change history: an object missing in 2 of 3 repeats is flagged, with the stretches relying on it",
          "[change_report]") {
  const Route route = route_of(20);
  ChangeReport::Config c;
  c.stretch_keyframes = 10;
  const ChangeReport seen = change_report(route, ticks_at(0, 19, taught_scene()), c);
  const ChangeReport gone = change_report(route, ticks_at(0, 19, without(taught_scene(), kBottle)), c);
  const ChangeHistory h = change_history(route, {gone, seen, gone}, c);
  CHECK(h.repeats == 3);
  REQUIRE(h.flagged.size() == 1);
  const ChangeHistory::Object& bottle = h.objects[h.flagged[0]];
  CHECK(bottle.class_name == "c39");
  CHECK(bottle.viewed == 3);
  CHECK(bottle.missing == 2);
  REQUIRE(bottle.relied_on_by.size() == 2);
  CHECK(bottle.relied_on_by[1].first == 10);
  CHECK(bottle.relied_on_by[1].share == Approx(1.0 / 3));               // 10 of the stretch's 30 taught boxes
  CHECK(change_history(route, {gone, seen, seen}, c).flagged.empty());  // missing once
}

TEST_CASE("change history: a report of another route is refused", "[change_report]") {
  const ChangeReport other = change_report(route_of(10), ticks_at(0, 9, taught_scene()));
  CHECK_THROWS_AS(change_history(route_of(20), {other}), std::invalid_argument);
}

TEST_CASE("change report config: JSON round trip, and an unknown key or a value out of range names the key",
          "[change_report]") {
  ChangeReport::Config c;
  c.stretch_keyframes = 25;
  CHECK(change_config_from_json(to_json(c)).stretch_keyframes == 25);
  CHECK_THROWS_WITH(change_config_from_json(nlohmann::json{{"stretch", 3}}), Catch::Contains("stretch: unknown key"));
  CHECK_THROWS_WITH(change_config_from_json(nlohmann::json{{"missing_seen_share", 2}}),
                    Catch::Contains("missing_seen_share"));
}

TEST_CASE("change report JSON: counts and one stretch per stretch_keyframes keyframes", "[change_report]") {
  const nlohmann::json j = to_json(change_report(route_of(120), ticks_at(0, 119, without(taught_scene(), kCup))));
  CHECK(j["counts"]["as_taught"] == 2);
  CHECK(j["counts"]["missing"] == 1);
  CHECK(j["stretches"].size() == 3);  // 50 + 50 + 20
  CHECK(j["objects"][2]["change"] == "missing");
}
