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

json timeline(const TestServer& s, const std::string& id) {
  return http(s.port(), "GET", "/api/flights/" + id + "/timeline", s.obs()).json();
}

std::filesystem::path flight_file(const TestServer& s, const std::string& id) {
  return s.dir.path / "data" / "flights" / (id + ".flight");
}

// Teaches "Flown" by hand until it has `keyframes` keyframes; returns the teach's flight id.
std::string teach_by_hand(const TestServer& s, int keyframes) {
  REQUIRE(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "Flown", "pilot": "manual"})").status == 201);
  wait_status(
      s.port(), s.obs(),
      [&](const json& st) { return st["mission"]["route"]["keyframe_count"].get<int>() >= keyframes; }, 10s);
  const json listed = flights(s);
  REQUIRE(listed.size() == 1);
  return listed[0]["id"];
}

// Teaches "Flown" by hand with `keyframes` keyframes and ends the teach; returns its flight id.
std::string taught_by_hand(const TestServer& s, int keyframes) {
  const std::string id = teach_by_hand(s, keyframes);
  REQUIRE(http(s.port(), "POST", "/api/teach/stop", s.op()).status == 200);
  return id;
}

struct TeachAndRepeat {
  std::string teach, repeat;  // flight ids
};

// Teaches "Flown" (8 keyframes), repeats it for half a second and stops the repeat.
TeachAndRepeat teach_and_brief_repeat(const TestServer& s) {
  const std::string teach = taught_by_hand(s, 8);
  REQUIRE(http(s.port(), "POST", "/api/repeat", s.op(), R"({"route": "flown"})").status == 200);
  wait_status(
      s.port(), s.obs(), [](const json& st) { return st["mission"]["state"] == "repeating"; }, 10s);
  std::this_thread::sleep_for(500ms);
  REQUIRE(http(s.port(), "POST", "/api/stop", s.op()).status == 200);
  const json listed = flights(s);
  REQUIRE(listed.size() == 2);
  return {teach, listed[1]["id"]};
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
  const std::string id = taught_by_hand(s, 5);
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
  const auto [teach, repeat] = teach_and_brief_repeat(s);
  const json summary = http(s.port(), "GET", "/api/flights/" + repeat, s.obs()).json();
  CHECK(summary["kind"] == "repeat");
  CHECK(summary["outcome"] == "aborted");
  CHECK(summary["reason"] == "stopped by the operator");
  REQUIRE(summary["relocalized"].size() >= 1);
  CHECK(summary["relocalized"][0]["keyframe"].is_number());
  for (const std::string& id : {teach, repeat}) {
    const ReplayResult replay = replay_flight(flight_file(s, id));
    INFO(id << (replay.first
                    ? ": " + replay.first->field + " " + replay.first->recorded + " -> " + replay.first->replayed
                    : ""));
    CHECK(replay.identical());
    CHECK(replay.ticks == http(s.port(), "GET", "/api/flights/" + id, s.obs()).json()["ticks"].get<std::int64_t>());
    CHECK(replay.ticks > 0);
  }
}

TEST_CASE("a file in the flights folder that is not a flight is listed as unreadable and can be deleted",
          "[server][flights]") {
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

TEST_CASE("a repeat's change report and its route's history are served, and a teach is a 422, an unknown flight a 404",
          "[server][flights][changes]") {
  TestServer s;
  const auto [teach, repeat] = teach_and_brief_repeat(s);
  const int keyframes = http(s.port(), "GET", "/api/routes/flown", s.obs()).json()["keyframe_count"];

  const auto answer = http(s.port(), "GET", "/api/flights/" + repeat + "/changes", s.obs());
  REQUIRE(answer.status == 200);
  const json report = answer.json();
  CHECK(report["route_id"] == "flown");
  CHECK(report["keyframes"] == keyframes);
  CHECK(report["path"].size() == std::size_t(keyframes));
  CHECK(report["ticks"].get<int>() >= 1);  // localized observations
  int counted = 0;
  for (const char* c : {"as_taught", "displaced", "missing", "not_viewed"}) counted += report["counts"][c].get<int>();
  CHECK(counted == int(report["objects"].size()));
  CHECK(report["stretches"].size() == std::size_t((keyframes + 49) / 50));

  const json history = http(s.port(), "GET", "/api/routes/flown/changes", s.obs()).json();
  CHECK(history["repeats"] == 1);
  REQUIRE(history["repeats_read"].size() == 1);
  CHECK(history["repeats_read"][0]["id"] == repeat);
  CHECK(history["repeats_read"][0]["counts"] == report["counts"]);
  CHECK(history["objects"].size() == report["objects"].size());

  const auto of_teach = http(s.port(), "GET", "/api/flights/" + teach + "/changes", s.obs());
  CHECK(of_teach.status == 422);
  CHECK_THAT(of_teach.json()["error"]["message"].get<std::string>(), Catch::Contains("is a teach"));
  CHECK(http(s.port(), "GET", "/api/flights/20200101-000000-000-repeat/changes", s.obs()).status == 404);
  CHECK(http(s.port(), "GET", "/api/routes/no-such-route/changes", s.obs()).status == 404);
  CHECK(http(s.port(), "GET", "/api/routes/flown/changes?last=0", s.obs()).status == 400);
}

TEST_CASE("the change report of a damaged flight is a 422 naming the damage", "[server][flights][changes]") {
  TestServer s;
  std::filesystem::create_directories(s.dir.path / "data" / "flights");
  std::ofstream(flight_file(s, "20200101-000000-000-repeat")) << "not a flight";
  const auto answer = http(s.port(), "GET", "/api/flights/20200101-000000-000-repeat/changes", s.obs());
  CHECK(answer.status == 422);
  CHECK(answer.json()["error"]["code"] == "unreadable");
  CHECK_THAT(answer.json()["error"]["message"].get<std::string>(), Catch::Contains("not a semvtr flight file"));
}

TEST_CASE("a teach's timeline is one teaching band over every tick, with the times of its images",
          "[server][flights][timeline]") {
  TestServer s;
  const std::string id = taught_by_hand(s, 5);
  const json summary = http(s.port(), "GET", "/api/flights/" + id, s.obs()).json();
  const auto answer = http(s.port(), "GET", "/api/flights/" + id + "/timeline", s.obs());
  REQUIRE(answer.status == 200);
  const json tl = answer.json();
  const std::int64_t ticks = summary["ticks"];
  CHECK(tl["ticks"] == ticks);
  REQUIRE(tl["bands"].size() == 1);
  CHECK(tl["bands"][0]["state"] == "teaching");
  CHECK(tl["bands"][0]["from_tick"] == 0);
  CHECK(tl["bands"][0]["to_tick"] == ticks - 1);
  CHECK(tl["to_s"].get<double>() - tl["from_s"].get<double>() == Approx(summary["duration_s"].get<double>()));
  CHECK(tl["images"].size() == summary["images"].get<std::size_t>());
  CHECK(tl["samples"]["tick"].size() == std::size_t(ticks));  // fewer than 2000: every tick
  CHECK(tl["samples"]["tick"].back() == ticks - 1);
  CHECK(tl["path"].empty());  // a teach has no route to follow
  CHECK(http(s.port(), "GET", "/api/flights/20200101-000000-000-teach/timeline", s.obs()).status == 404);
}

TEST_CASE("a repeat's timeline has contiguous bands from relocalizing on, its route path and keyframe trace",
          "[server][flights][timeline]") {
  TestServer s;
  const std::string repeat = teach_and_brief_repeat(s).repeat;
  const json tl = timeline(s, repeat);
  const json& bands = tl["bands"];
  REQUIRE(bands.size() >= 2);
  CHECK(bands[0]["state"] == "relocalizing");
  CHECK(bands[0]["from_tick"] == 0);
  for (std::size_t i = 1; i < bands.size(); ++i) {
    CHECK(bands[i]["from_tick"] == bands[i - 1]["to_tick"].get<std::int64_t>() + 1);
    CHECK(bands[i]["state"] != bands[i - 1]["state"]);
  }
  CHECK(bands.back()["to_tick"] == tl["ticks"].get<std::int64_t>() - 1);
  CHECK(tl["path"].size() ==
        http(s.port(), "GET", "/api/routes/flown", s.obs()).json()["keyframe_count"].get<std::size_t>());
  bool matched = false;
  for (const json& k : tl["samples"]["keyframe"]) matched = matched || k.is_number();
  CHECK(matched);
}

TEST_CASE("a flight's camera image nearest t is its JPEG, and a bad t is a 400, no flight a 404, no images a 404",
          "[server][flights][timeline]") {
  TestServer s;
  const std::string id = taught_by_hand(s, 16);  // a few seconds: more than one 1 Hz image
  const json tl = timeline(s, id);
  REQUIRE(tl["images"].size() >= 2);
  const double first = tl["images"][0], second = tl["images"][1];
  const auto image_at = [&](double t) {
    char q[64];
    std::snprintf(q, sizeof q, "%.17g", t);
    return http(s.port(), "GET", "/api/flights/" + id + "/image?t=" + q, s.obs());
  };
  const auto one = image_at(first);
  REQUIRE(one.status == 200);
  CHECK(one.headers.at("content-type") == "image/jpeg");
  REQUIRE(one.body.size() > 100);
  CHECK(std::uint8_t(one.body[0]) == 0xFF);
  CHECK(std::uint8_t(one.body[1]) == 0xD8);
  CHECK(std::stod(one.headers.at("x-image-time")) == first);
  const auto nearer_second = image_at(second - 0.3 * (second - first));
  REQUIRE(nearer_second.status == 200);
  CHECK(std::stod(nearer_second.headers.at("x-image-time")) == second);
  const auto nearer_first = image_at(first + 0.3 * (second - first));
  CHECK(std::stod(nearer_first.headers.at("x-image-time")) == first);

  const auto ask = [&](const std::string& q) {
    return http(s.port(), "GET", "/api/flights/" + id + "/image" + q, s.obs());
  };
  for (const char* q : {"?t=abc", "?t=1.5s", "?t=nan", "?t=inf", "?t="}) {
    INFO(q);
    const auto bad = ask(q);
    CHECK(bad.status == 400);
    CHECK_THAT(bad.json()["error"]["message"].get<std::string>(), Catch::Contains("t: expected seconds"));
  }
  const auto missing = ask("");
  CHECK(missing.status == 400);
  CHECK_THAT(missing.json()["error"]["message"].get<std::string>(), Catch::Contains("t: missing"));
  const auto outside = ask("?t=1e9");
  CHECK(outside.status == 400);
  CHECK_THAT(outside.json()["error"]["message"].get<std::string>(), Catch::Contains("outside the flight"));
  CHECK(ask("?t=-1e9").status == 400);
  CHECK(http(s.port(), "GET", "/api/flights/20200101-000000-000-teach/image?t=0", s.obs()).status == 404);
}

TEST_CASE("a flight recorded without images answers its image with a 404", "[server][flights][timeline]") {
  TestServer s(nullptr, [](server::ServerConfig& c) { c.pipeline.flights.image_hz = 0; });
  const std::string id = taught_by_hand(s, 5);
  const json tl = timeline(s, id);
  CHECK(tl["images"].empty());
  const auto none =
      http(s.port(), "GET", "/api/flights/" + id + "/image?t=" + std::to_string(tl["from_s"].get<double>()), s.obs());
  CHECK(none.status == 404);
  CHECK_THAT(none.json()["error"]["message"].get<std::string>(), Catch::Contains("recorded no camera image"));
}

TEST_CASE("the timeline and image of a file that is not a flight are a 422 naming the damage",
          "[server][flights][timeline]") {
  TestServer s;
  std::filesystem::create_directories(s.dir.path / "data" / "flights");
  std::ofstream(flight_file(s, "20200101-000000-000-repeat")) << "not a flight";
  for (const char* what : {"/timeline", "/image?t=0"}) {
    INFO(what);
    const auto answer = http(s.port(), "GET", std::string("/api/flights/20200101-000000-000-repeat") + what, s.obs());
    CHECK(answer.status == 422);
    CHECK(answer.json()["error"]["code"] == "unreadable");
    CHECK_THAT(answer.json()["error"]["message"].get<std::string>(), Catch::Contains("not a semvtr flight file"));
  }
}

namespace {

// GET /api/flights/{id}/heatmap at t, exactly as the console asks it.
HttpResult heatmap_at(const TestServer& s, const std::string& id, double t) {
  char q[64];
  std::snprintf(q, sizeof q, "%.17g", t);
  return http(s.port(), "GET", "/api/flights/" + id + "/heatmap?t=" + q, s.obs());
}

}  // namespace

TEST_CASE("a repeat's heatmap at t is the one recorded last at or before t, shaped as the live stream's",
          "[server][flights][timeline]") {
  TestServer s;
  const std::string repeat = teach_and_brief_repeat(s).repeat;
  const json tl = timeline(s, repeat);
  const json& times = tl["heatmaps"];
  REQUIRE(times.size() >= 2);
  const double first = times[0], second = times[1];
  const auto one = heatmap_at(s, repeat, first);
  REQUIRE(one.status == 200);
  const json h = one.json();
  CHECK(h["t_s"] == first);
  CHECK(h["route_size"] == 8);
  CHECK(h["scale"] == 255);
  REQUIRE(h["rows"].get<int>() > 0);
  REQUIRE(h["cols"].get<int>() > 0);
  CHECK(h["values"].size() == h["rows"].get<std::size_t>() * h["cols"].get<std::size_t>());
  const auto between = heatmap_at(s, repeat, first + 0.5 * (second - first)).json();
  CHECK(between["tick"] == h["tick"]);  // the heatmap as it still was then
  const auto later = heatmap_at(s, repeat, second).json();
  CHECK(later["tick"].get<std::int64_t>() > h["tick"].get<std::int64_t>());
  // Every one is a window of the repeat: observations in it, and the route's keyframes scored.
  for (const json& t : times) {
    const json each = heatmap_at(s, repeat, t).json();
    INFO(each.dump());
    CHECK(each["cols"].get<int>() >= 1);
    int lit = 0;
    for (const json& v : each["values"]) lit += v.get<int>() > 0;
    CHECK(lit > 0);
  }
}

TEST_CASE("a teach's heatmap, and a repeat's before its first heatmap, are a 404 saying so",
          "[server][flights][timeline]") {
  TestServer s;
  const TeachAndRepeat flown = teach_and_brief_repeat(s);
  const json teach = timeline(s, flown.teach);
  CHECK(teach["heatmaps"].empty());
  const auto none = heatmap_at(s, flown.teach, teach["from_s"]);
  CHECK(none.status == 404);
  CHECK_THAT(none.json()["error"]["message"].get<std::string>(), Catch::Contains("recorded no heatmap"));
  const json repeat = timeline(s, flown.repeat);
  REQUIRE_FALSE(repeat["heatmaps"].empty());
  const double first = repeat["heatmaps"][0];
  if (first > repeat["from_s"].get<double>()) {  // the first tick had no heatmap when its tick is odd-numbered
    const auto early = heatmap_at(s, flown.repeat, repeat["from_s"]);
    CHECK(early.status == 404);
    CHECK_THAT(early.json()["error"]["message"].get<std::string>(), Catch::Contains("no heatmap yet"));
  }
  CHECK(http(s.port(), "GET", "/api/flights/" + flown.repeat + "/heatmap?t=abc", s.obs()).status == 400);
  CHECK(http(s.port(), "GET", "/api/flights/20200101-000000-000-repeat/heatmap?t=0", s.obs()).status == 404);
}

TEST_CASE("a repeat recorded without heatmaps answers its heatmap with a 404", "[server][flights][timeline]") {
  TestServer s(nullptr, [](server::ServerConfig& c) { c.pipeline.flights.heatmap_every_ticks = 0; });
  const std::string repeat = teach_and_brief_repeat(s).repeat;
  const json tl = timeline(s, repeat);
  CHECK(tl["heatmaps"].empty());
  const auto none = heatmap_at(s, repeat, tl["to_s"]);
  CHECK(none.status == 404);
  CHECK(none.json()["error"]["code"] == "not_found");
}

TEST_CASE("the heatmap of a flight torn down to its file header is a 422, and the server answers on",
          "[server][flights][timeline]") {
  TestServer s;
  const std::string repeat = teach_and_brief_repeat(s).repeat;
  const json tl = timeline(s, repeat);
  REQUIRE_FALSE(tl["heatmaps"].empty());
  const double at = tl["heatmaps"].back();
  const auto file = flight_file(s, repeat);
  std::filesystem::resize_file(file, 16 + 8);
  const auto damaged = heatmap_at(s, repeat, at);
  CHECK(damaged.status == 422);
  CHECK(damaged.json()["error"]["code"] == "unreadable");
  CHECK_THAT(damaged.json()["error"]["message"].get<std::string>(), Catch::Contains("no whole header record"));
  CHECK(http(s.port(), "GET", "/api/flights", s.obs()).status == 200);
}
