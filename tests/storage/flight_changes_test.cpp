// The change report read from flight files: the route the flight carries, only the localized
// observations, the detections filtered as the recorded configuration's matcher saw them.

#include <catch2/catch.hpp>

#include <fstream>

#include "semvtr/storage/flight_changes.hpp"
#include "semvtr/storage/flight_store.hpp"
#include "store_fixtures.hpp"

namespace semvtr {
namespace {

using test::TempDir;

Detection chair(float confidence = 0.9f) { return {56, "chair", {100, 100, 140, 160}, confidence}; }

Route chair_route(int keyframes) {
  Route r;
  r.name = "Lab loop";
  r.camera = {640, 480};
  for (int k = 0; k < keyframes; ++k) {
    Keyframe kf;
    kf.timestamp_s = 0.18 * k;
    kf.scene.objects = {chair()};
    r.keyframes.push_back(kf);
  }
  return r;
}

FlightHeader header(FlightKind kind) {
  FlightHeader h;
  h.kind = kind;
  h.route_id = "lab";
  h.camera = {640, 480};
  return h;
}

// A step matched to `keyframe`; `fresh`: an observation (a new match), `localized` its verdict.
Mission::Step step(int keyframe, bool fresh = true, bool localized = true) {
  Mission::Step s;
  s.state = MissionState::repeating;
  RepeatStep r;
  r.state = s.state;
  r.observation = fresh;
  r.localized = localized;
  r.keyframe = KeyframeIndex{keyframe};
  if (fresh) r.match = MatchResult{localized, KeyframeIndex{keyframe}, 0.9, 1, 0.9, 2, false, false, 5};
  s.repeat = r;
  return s;
}

// Records a repeat of `route`: one tick per keyframe seeing `seen`, and as many held ticks between.
std::filesystem::path record(const FlightStore& store, const Route& route, const std::vector<Detection>& seen) {
  auto recorder = store.start(header(FlightKind::repeat), &route);
  for (int k = 0; k < int(route.size()); ++k) {
    recorder->tick(0.2 * k, seen, {}, step(k));
    recorder->tick(0.2 * k + 0.1, seen, {}, step(k, false));
  }
  recorder->finish("finished", "route finished");
  return store.path(recorder->id());
}

}  // namespace

TEST_CASE("a recorded repeat's change report reads its localized observations only") {
  TempDir dir;
  const FlightStore store(dir.path());
  const FlightChanges c = flight_changes(record(store, chair_route(10), {chair()}));
  CHECK(c.route.size() == 10);
  CHECK(c.ticks.size() == 10);  // the 10 held ticks between observations are not read
  CHECK(c.report.ticks == 10);
  REQUIRE(c.report.objects.size() == 1);
  CHECK(c.report.objects[0].change == ObjectChange::as_taught);
  CHECK(c.report.objects[0].expected == 10);
}

TEST_CASE("detections below the recorded configuration's confidence do not count as seen") {
  TempDir dir;
  const FlightStore store(dir.path());
  // 0.5 < the default filter.min_confidence 0.55: the matcher did not see the chair, nor does the report.
  const FlightChanges c = flight_changes(record(store, chair_route(10), {chair(0.5f)}));
  REQUIRE(c.report.objects.size() == 1);
  CHECK(c.report.objects[0].change == ObjectChange::missing);
  CHECK(c.ticks[0].detections.empty());
}

TEST_CASE("a teach has no change report: StoreError corrupt saying so") {
  TempDir dir;
  const FlightStore store(dir.path());
  std::string id;
  {
    auto recorder = store.start(header(FlightKind::teach));
    id = recorder->id();
    recorder->finish("taught", "teaching finished");
  }
  try {
    flight_changes(store.path(id));
    FAIL("no error");
  } catch (const StoreError& e) {
    CHECK(e.kind == StoreError::Kind::corrupt);
    CHECK_THAT(e.what(), Catch::Contains("is a teach"));
  }
}

TEST_CASE("a history of flights skips an unreadable one and one of another route, saying why") {
  TempDir dir;
  const FlightStore store(dir.path());
  const auto a = record(store, chair_route(10), {});
  const auto b = record(store, chair_route(12), {});
  const auto c = record(store, chair_route(10), {});
  const auto junk = dir.path() / "junk.flight";
  std::ofstream(junk) << "not a flight";
  const FlightsHistory h = flights_history({a, b, junk, c});
  REQUIRE(h.flights.size() == 2);
  CHECK(h.files == std::vector<std::filesystem::path>{a, c});
  REQUIRE(h.skipped.size() == 2);
  CHECK(h.skipped[0].file == b);
  CHECK_THAT(h.skipped[0].reason, Catch::Contains("another route"));
  CHECK(h.skipped[1].file == junk);
  CHECK(h.history.repeats == 2);
  REQUIRE(h.history.flagged.size() == 1);  // the chair, missing in both
  CHECK(h.history.objects[0].missing == 2);
}

}  // namespace semvtr
