// The flights API: every teach and repeat is recorded to DATA/flights/, listed, summarised,
// paged and deleted over HTTP; what the server recorded replays with every decision identical.

#include <catch2/catch.hpp>

#include <fstream>

#include "semvtr/storage/flight_replay.hpp"
#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

json flights(const TestServer& s) { return http(s.port(), "GET", "/api/flights", s.obs()).json()["flights"]; }

std::filesystem::path flight_file(const TestServer& s, const std::string& id) {
  return s.dir.path / "data" / "flights" / (id + ".flight");
}

// Teaches "Flown" by hand until it has `keyframes` keyframes; returns the teach's flight id.
std::string teach_by_hand(const TestServer& s, int keyframes) {
  REQUIRE(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "Flown", "pilot": "manual"})").status == 201);
  wait_status(s.port(), s.obs(), [&](const json& st) { return st["mission"]["route"]["keyframe_count"].get<int>() >= keyframes; }, 10s);
  const json listed = flights(s);
  REQUIRE(listed.size() == 1);
  return listed[0]["id"];
}

}  // namespace

TEST_CASE("a teach is recorded as a flight, refused deletion while recorded", "[server][flights]") {
  TestServer s;
  const std::string id = teach_by_hand(s, 5);
  json row = flights(s)[0];
  CHECK(row["kind"] == "teach");
  CHECK(row["route_id"] == "flown");
  CHECK(row["recording"] == true);
  CHECK(row["outcome"] == "recording");
  const auto refused = http(s.port(), "DELETE", "/api/flights/" + id, s.op());
  CHECK(refused.status == 409);
  CHECK_THAT(refused.json()["error"]["message"].get<std::string>(), Catch::Contains("being recorded"));
  REQUIRE(http(s.port(), "POST", "/api/teach/stop", s.op()).status == 200);

  const json summary = http(s.port(), "GET", "/api/flights/" + id, s.obs()).json();
  CHECK(summary["recording"] == false);
  CHECK(summary["outcome"] == "taught");
  CHECK(summary["ticks"].get<int>() >= 5);
  CHECK(summary["images"].get<int>() >= 1);  // 1 Hz from the first tick on
  CHECK(summary["camera"]["width_px"] == 320);
  CHECK(summary["duration_s"].get<double>() > 0);
  CHECK(http(s.port(), "DELETE", "/api/flights/" + id, s.op()).status == 200);
  CHECK(http(s.port(), "GET", "/api/flights/" + id, s.obs()).status == 404);
  CHECK(http(s.port(), "DELETE", "/api/flights/" + id, s.op()).status == 404);
  CHECK(flights(s).empty());
}

TEST_CASE("a flight's ticks come in pages of at most 500, bad bounds are a 400", "[server][flights]") {
  TestServer s;
  const std::string id = teach_by_hand(s, 5);
  REQUIRE(http(s.port(), "POST", "/api/teach/stop", s.op()).status == 200);
  const json page = http(s.port(), "GET", "/api/flights/" + id + "/ticks?from=1&to=4", s.obs()).json();
  REQUIRE(page["ticks"].size() == 3);
  CHECK(page["ticks"][0]["index"] == 1);
  CHECK(page["ticks"][2]["index"] == 3);
  CHECK(page["ticks"][0]["detections"][0]["class"] == "chair");
  CHECK(page["ticks"][0]["state"] == "teaching");
  CHECK(page["next"].is_null());
  const json clamped = http(s.port(), "GET", "/api/flights/" + id + "/ticks?from=2&to=100000", s.obs()).json();
  CHECK(clamped["to"] == 502);
  const auto bad = http(s.port(), "GET", "/api/flights/" + id + "/ticks?from=x", s.obs());
  CHECK(bad.status == 400);
  CHECK_THAT(bad.json()["error"]["message"].get<std::string>(), Catch::Contains("from: expected a tick index"));
  CHECK(http(s.port(), "GET", "/api/flights/" + id + "/ticks?from=5&to=2", s.obs()).status == 400);
  CHECK(http(s.port(), "GET", "/api/flights/" + id + "/ticks?from=-1", s.obs()).status == 400);
  CHECK(http(s.port(), "GET", "/api/flights/no-such/ticks", s.obs()).status == 404);
  CHECK(http(s.port(), "GET", "/api/flights/..", s.obs()).status == 400);
}

TEST_CASE("the server's teach and repeat flights replay with every decision identical", "[server][flights][replay]") {
  TestServer s;
  const std::string teach = teach_by_hand(s, 8);
  REQUIRE(http(s.port(), "POST", "/api/teach/stop", s.op()).status == 200);
  REQUIRE(http(s.port(), "POST", "/api/repeat", s.op(), R"({"route": "flown"})").status == 200);
  wait_status(s.port(), s.obs(), [](const json& st) { return st["mission"]["state"] == "repeating"; }, 10s);
  std::this_thread::sleep_for(500ms);
  REQUIRE(http(s.port(), "POST", "/api/stop", s.op()).status == 200);

  const json listed = flights(s);
  REQUIRE(listed.size() == 2);
  const std::string repeat = listed[1]["id"];
  const json summary = http(s.port(), "GET", "/api/flights/" + repeat, s.obs()).json();
  CHECK(summary["kind"] == "repeat");
  CHECK(summary["outcome"] == "aborted");
  CHECK(summary["reason"] == "stopped by the operator");
  REQUIRE(summary["relocalized"].size() >= 1);
  CHECK(summary["relocalized"][0]["keyframe"].is_number());
  for (const std::string& id : {teach, repeat}) {
    const ReplayResult replay = replay_flight(flight_file(s, id));
    INFO(id << (replay.first ? ": " + replay.first->field + " " + replay.first->recorded + " -> " + replay.first->replayed : ""));
    CHECK(replay.identical());
    CHECK(replay.ticks == http(s.port(), "GET", "/api/flights/" + id, s.obs()).json()["ticks"].get<std::int64_t>());
    CHECK(replay.ticks > 0);
  }
}

TEST_CASE("a file in the flights folder that is not a flight is listed as unreadable and can be deleted", "[server][flights]") {
  TestServer s;
  std::filesystem::create_directories(s.dir.path / "data" / "flights");
  std::ofstream(flight_file(s, "20200101-000000-000-teach")) << "not a flight";
  const json listed = flights(s);
  REQUIRE(listed.size() == 1);
  CHECK(listed[0]["outcome"] == "unreadable");
  const auto summary = http(s.port(), "GET", "/api/flights/20200101-000000-000-teach", s.obs());
  CHECK(summary.status == 200);
  CHECK_THAT(summary.json()["reason"].get<std::string>(), Catch::Contains("not a semvtr flight file"));
  const auto ticks = http(s.port(), "GET", "/api/flights/20200101-000000-000-teach/ticks", s.obs());
  CHECK(ticks.status == 422);
  CHECK(ticks.json()["error"]["code"] == "unreadable");
  CHECK(http(s.port(), "DELETE", "/api/flights/20200101-000000-000-teach", s.op()).status == 200);
  CHECK(flights(s).empty());
}
