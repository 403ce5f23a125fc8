#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "semvtr/drone/world.hpp"

using namespace semvtr;
using nlohmann::json;

namespace {

const std::string kWorlds = std::string(SEMVTR_SHARED_DIR) + "/worlds";

json arena_json() {
  std::ifstream in(kWorlds + "/sfu-arena.json");
  return json::parse(in);
}

}  // namespace

TEST_CASE("every shared world loads", "[world]") {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kWorlds)) {
    if (entry.path().extension() != ".json") continue;
    INFO(entry.path());
    const World w = load_world(entry.path().string());
    CHECK(w.format == "semvtr-world/1");
    CHECK(!w.objects.empty());
    CHECK(w.teach.path.size() >= 2);
    ++count;
  }
  CHECK(count >= 4);
}

TEST_CASE("the arena file's values arrive in the struct", "[world]") {
  const World w = load_world(kWorlds + "/sfu-arena.json");
  CHECK(w.name == "sfu-arena");
  CHECK(w.arena.max == Point2{10.0, 6.0});
  CHECK(w.arena.ceiling_m == 3.0);
  REQUIRE(w.walls.size() == 1);
  CHECK(w.walls[0].id == "divider");
  CHECK(w.walls[0].to == Point2{5.0, 4.0});
  REQUIRE(w.objects.size() == 18);
  CHECK(w.objects[7].class_name == "chair");
  CHECK(w.objects[7].class_id == 56);
  CHECK(w.objects[7].yaw_deg == 270);
  CHECK(w.objects[4].position == Point3{2.6, 5.8, 0.75});
  CHECK(w.camera.pitch_deg == -8.0);
  CHECK(w.detector.confidence.mean == 0.78);
  CHECK(w.detector.confusions.size() == 3);
  CHECK(w.detector.class_recall_of("chair") == 1.0);
  CHECK(w.vehicle.response_time_s == 0.25);
  CHECK(w.teach.path.back() == Point2{7.5, 2.4});
  CHECK(w.repeat.altitudes_m == std::vector<double>{1.5, 2.1});
}

TEST_CASE("class_recall of the spotlights world is read per class", "[world]") {
  const World w = load_world(kWorlds + "/sfu-arena-spotlights.json");
  CHECK(w.detector.class_recall_of("keyboard") == 0.3);
  CHECK(w.detector.class_recall_of("tv") == 1.0);
}

TEST_CASE("the built-in default world is the shipped sfu-arena", "[world]") {
  CHECK(builtin_world_names() == std::vector<std::string>{"sfu-arena"});
  const World w = default_world();
  CHECK(w.name == "sfu-arena");
  CHECK(w.source == "builtin:sfu-arena");
  CHECK(w.objects.size() == load_world(kWorlds + "/sfu-arena.json").objects.size());
  CHECK_THROWS_AS(builtin_world("atlantis"), std::invalid_argument);
}

TEST_CASE("a built-in world is named with or without builtin:", "[world]") {
  CHECK(world_named("builtin:sfu-arena").source == "builtin:sfu-arena");
  CHECK(world_named("sfu-arena").source == "builtin:sfu-arena");
}

TEST_CASE("a world spec with a '/' or .json is a file", "[world]") {
  CHECK(world_named(kWorlds + "/sfu-arena.json").source == kWorlds + "/sfu-arena.json");
  CHECK_THROWS_WITH(world_named("no-such.json"), Catch::Contains("no-such.json: cannot open"));
}

TEST_CASE("an unknown built-in world lists the built-in ones", "[world]") {
  CHECK_THROWS_WITH(world_named("builtin:atlantis"),
                    Catch::Contains("no built-in world named \"atlantis\" (built in: sfu-arena;"));
}

TEST_CASE("a missing key is an error naming the file and the key", "[world]") {
  json j = arena_json();
  j["vehicle"].erase("radius_m");
  CHECK_THROWS_WITH(parse_world(j, "w.json"),
                    Catch::Contains("w.json") && Catch::Contains("vehicle.radius_m") && Catch::Contains("missing"));
  j = arena_json();
  j.erase("teach");
  CHECK_THROWS_WITH(parse_world(j, "w.json"), Catch::Contains("teach: missing"));
}

TEST_CASE("a wrong type is an error naming the key path", "[world]") {
  json j = arena_json();
  j["objects"][3]["size"] = {1.0, 2.0};
  CHECK_THROWS_WITH(parse_world(j, "sfu-arena.json"),
                    "sfu-arena.json: objects[3].size: expected an array of 3 numbers");
  j = arena_json();
  j["camera"]["fps"] = "thirty";
  CHECK_THROWS_WITH(parse_world(j, "w.json"), Catch::Contains("camera.fps: expected a number"));
  j = arena_json();
  j["repeat"]["random_heading"] = 1;
  CHECK_THROWS_WITH(parse_world(j, "w.json"), Catch::Contains("repeat.random_heading"));
}

TEST_CASE("an object class that is not a COCO name is an error naming the key", "[world]") {
  json j = arena_json();
  j["objects"][2]["class"] = "parasol";
  CHECK_THROWS_WITH(parse_world(j, "w.json"), Catch::Contains("objects[2].class") && Catch::Contains("parasol"));
  j = arena_json();
  j["detector"]["confusions"][1]["to"] = "television";
  CHECK_THROWS_WITH(parse_world(j, "w.json"), Catch::Contains("detector.confusions[1].to"));
  j = arena_json();
  j["detector"]["class_recall"]["sofa"] = 0.5;
  CHECK_THROWS_WITH(parse_world(j, "w.json"), Catch::Contains("detector.class_recall.sofa"));
}

TEST_CASE("out-of-range values and duplicate ids are refused", "[world]") {
  json j = arena_json();
  j["objects"][0]["detectability"] = 1.5;
  CHECK_THROWS_WITH(parse_world(j, "w.json"), Catch::Contains("objects[0].detectability"));
  j = arena_json();
  j["objects"][1]["id"] = "plant-w";
  CHECK_THROWS_WITH(parse_world(j, "w.json"), Catch::Contains("objects[1].id") && Catch::Contains("unique"));
  j = arena_json();
  j["format"] = "semvtr-world/2";
  CHECK_THROWS_WITH(parse_world(j, "w.json"), Catch::Contains("format"));
}

TEST_CASE("unknown keys are ignored", "[world]") {
  json j = arena_json();
  j["weather"] = "sunny";
  j["objects"][0]["colour"] = "green";
  CHECK(parse_world(j, "w.json").objects.size() == 18);
}

TEST_CASE("a file that is not JSON, or not there, is an error naming it", "[world]") {
  const auto path = (std::filesystem::temp_directory_path() / "semvtr-broken-world.json").string();
  std::ofstream(path) << "{ \"format\": \"semvtr-world/1\", ";
  CHECK_THROWS_WITH(load_world(path), Catch::Contains(path) && Catch::Contains("not valid JSON"));
  std::ofstream(path) << "{ \"format\": \"semvtr-world/1\", \"arena\": 4809e99999999 }";  // beyond a double
  CHECK_THROWS_WITH(load_world(path), Catch::Contains(path) && Catch::Contains("not valid JSON"));
  std::filesystem::remove(path);
  CHECK_THROWS_WITH(load_world(path), Catch::Contains(path) && Catch::Contains("cannot open"));
}

TEST_CASE("a world that names no camera latency has the Bebop 2's 200 ms, and a file keeps it", "[world]") {
  json j = arena_json();
  REQUIRE_FALSE(j["camera"].contains("latency_ms"));
  const World w = parse_world(j, "arena");
  CHECK(w.camera.latency_ms == 200);
  CHECK(to_json(w)["camera"]["latency_ms"] == 200);
  j["camera"]["latency_ms"] = 0;
  const World none = parse_world(j, "arena");
  CHECK(none.camera.latency_ms == 0);
  CHECK(parse_world(to_json(none), "again").camera.latency_ms == 0);
}
