// objects[].appearance and render.lighting in world files (world-format.md, "Pictures for a real
// detector"): parsing, the round trip through to_json, and the errors of bad input.

#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "picture_fixtures.hpp"
#include "semvtr/drone/world.hpp"

using namespace semvtr;
using namespace semvtr::test;
using nlohmann::json;

namespace {

const std::string kWorlds = std::string(SEMVTR_SHARED_DIR) + "/worlds";

const WorldObject& object(const World& w, const std::string& id) {
  for (const auto& o : w.objects)
    if (o.id == id) return o;
  FAIL("no object " << id);
  throw;
}

// The empty room with one picture object `o` and `lighting` (when not null).
json room_with(const json& o, const json& lighting = nullptr) {
  json j = empty_room();
  j["objects"].push_back(o);
  if (!lighting.is_null()) j["render"]["lighting"] = lighting;
  return j;
}

json green_object() {
  return picture_object("sign", solid_picture("green.png", 20, 10, {0, 255, 0}), "camera", {5, 3, 0}, {1, 1, 1});
}

std::string error_of(const json& j) {
  try {
    picture_world(j);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("photo-arena's appearances arrive in the objects", "[world][picture]") {
  require_stamps();
  const World w = load_world(kWorlds + "/photo-arena.json");
  const auto& stop = object(w, "stop-n");
  REQUIRE(stop.appearance);
  CHECK(stop.appearance->image == "tuxpaint:town/roadsigns/stop.png");
  CHECK(stop.appearance->facing == Appearance::Facing::yaw);
  CHECK(stop.appearance->picture != nullptr);
  CHECK(object(w, "onion-w").appearance->facing == Appearance::Facing::camera);
  CHECK(w.has_pictures());
  REQUIRE(w.render.lighting);
  CHECK(w.render.lighting->exposure == 1.0);
  CHECK(w.render.lighting->spots.empty());
}

TEST_CASE("photo-arena-dim's lighting arrives in render.lighting", "[world][picture]") {
  require_stamps();
  const World w = load_world(kWorlds + "/photo-arena-dim.json");
  REQUIRE(w.render.lighting);
  const Lighting& l = *w.render.lighting;
  CHECK(l.exposure == 0.45);
  CHECK(l.tint == std::array<double, 3>{1.1, 0.95, 0.75});
  CHECK(l.noise_sigma == 6.0);
  REQUIRE(l.spots.size() == 2);
  CHECK(l.spots[0].position == Point2{9.3, 4.75});
  CHECK(l.spots[0].radius_m == 1.5);
  CHECK(l.spots[1].gain == 1.8);
}

TEST_CASE("objects showing the same picture, and copies of a world, share its pixels", "[world][picture]") {
  require_stamps();
  const World w = load_world(kWorlds + "/photo-arena.json");
  CHECK(object(w, "button-ne-1").appearance->picture == object(w, "button-s-2").appearance->picture);
  const World copy = w;  // NOLINT(performance-unnecessary-copy-initialization): the copy is what is tested
  CHECK(object(copy, "stop-n").appearance->picture == object(w, "stop-n").appearance->picture);
}

TEST_CASE("a world without appearance or render keys has no pictures", "[world][picture]") {
  const World w = default_world();
  CHECK_FALSE(w.has_pictures());
  CHECK_FALSE(w.render.lighting);
  CHECK_FALSE(to_json(w).contains("render"));
}

TEST_CASE("to_json writes appearance and lighting that parse_world reads back equal", "[world][picture]") {
  require_stamps();
  const World w = load_world(kWorlds + "/photo-arena-dim.json");
  const json once = to_json(w);
  CHECK(once["objects"][0]["appearance"]["image"] == "tuxpaint:food/vegetables/onion.png");
  const World back = parse_world(once, w.source);
  CHECK(to_json(back) == once);
  CHECK(object(back, "jet-e").appearance == object(w, "jet-e").appearance);
}

TEST_CASE("an image path without a package is relative to the world file", "[world][picture]") {
  const World w = picture_world(room_with(green_object()));
  REQUIRE(w.objects[0].appearance);
  CHECK(w.objects[0].appearance->image == "green.png");
  CHECK(w.objects[0].appearance->picture != nullptr);
  CHECK_THROWS_WITH(parse_world(room_with(green_object()), "/nonexistent/world.json"),
                    Catch::Contains("/nonexistent/green.png"));
}

TEST_CASE("a missing package picture names the object and the package to install", "[world][picture]") {
  json o = green_object();
  o["appearance"]["image"] = "tuxpaint:no/such/stamp.png";
  const std::string e = error_of(room_with(o));
  CHECK_THAT(e, Catch::Contains("world.json: objects[0].appearance.image") && Catch::Contains("\"sign\"") &&
                    Catch::Contains("/usr/share/tuxpaint/stamps/no/such/stamp.png") &&
                    Catch::Contains("install the Debian package tuxpaint-stamps-default"));
  o["appearance"]["image"] = "opencv:nothing.jpg";
  CHECK_THAT(error_of(room_with(o)), Catch::Contains("install the Debian package opencv-doc"));
  o["appearance"]["image"] = "darknet:nothing.jpg";
  CHECK_THAT(error_of(room_with(o)), Catch::Contains("install the Debian package darknet"));
}

TEST_CASE("an unknown picture package is an error naming the key", "[world][picture]") {
  json o = green_object();
  o["appearance"]["image"] = "gimp:brushes/pepper.png";
  CHECK_THAT(error_of(room_with(o)),
             Catch::Contains("objects[0].appearance.image") && Catch::Contains("unknown picture package \"gimp\""));
}

TEST_CASE("a picture file of zero bytes is an error naming the object", "[world][picture]") {
  std::filesystem::create_directories(kPictureDir);
  std::ofstream(kPictureDir / "empty.png").close();  // nothing half-written: it stays empty
  json o = green_object();
  o["appearance"]["image"] = "empty.png";
  CHECK_THAT(error_of(room_with(o)), Catch::Contains("objects[0].appearance.image") && Catch::Contains("\"sign\"") &&
                                         Catch::Contains("empty (0 bytes)"));
}

TEST_CASE("a file that is not a picture is an error naming the object", "[world][picture]") {
  std::filesystem::create_directories(kPictureDir);
  std::ofstream(kPictureDir / "text.png") << "not a picture at all";
  json o = green_object();
  o["appearance"]["image"] = "text.png";
  CHECK_THAT(error_of(room_with(o)), Catch::Contains("\"sign\"") && Catch::Contains("not a picture OpenCV can read"));
}

TEST_CASE("a fully transparent picture is an error, not a silent blank", "[world][picture]") {
  json o = green_object();
  o["appearance"]["image"] = write_picture("clear.png", cv::Mat(8, 8, CV_8UC4, cv::Scalar(0, 255, 0, 0)));
  CHECK_THAT(error_of(room_with(o)), Catch::Contains("\"sign\"") && Catch::Contains("fully transparent"));
}

TEST_CASE("an unknown facing is an error naming the key", "[world][picture]") {
  json o = green_object();
  o["appearance"]["facing"] = "sideways";
  CHECK_THAT(error_of(room_with(o)), Catch::Contains("objects[0].appearance.facing") &&
                                         Catch::Contains("expected \"camera\" or \"yaw\", got \"sideways\""));
  o["appearance"].erase("facing");
  CHECK_THAT(error_of(room_with(o)), Catch::Contains("objects[0].appearance.facing: missing"));
}

TEST_CASE("an exposure of zero or beyond 20 is an error naming the key", "[world][picture]") {
  CHECK_THAT(error_of(room_with(green_object(), {{"exposure", 0.0}})), Catch::Contains("render.lighting.exposure"));
  CHECK_THAT(error_of(room_with(green_object(), {{"exposure", 45.0}})),
             Catch::Contains("render.lighting.exposure") && Catch::Contains("(0, 20]"));
}

TEST_CASE("a negative tint, or not three of them, is an error naming the key", "[world][picture]") {
  CHECK_THAT(error_of(room_with(green_object(), {{"tint", {1.0, -0.5, 1.0}}})),
             Catch::Contains("render.lighting.tint[1]"));
  CHECK_THAT(error_of(room_with(green_object(), {{"tint", {1.0, 1.0}}})),
             Catch::Contains("render.lighting.tint") && Catch::Contains("3 numbers"));
}

TEST_CASE("a spot of radius zero or a negative gain is an error naming the key", "[world][picture]") {
  const json spot = {{"position", {5.0, 3.0}}, {"radius_m", 0.0}, {"gain", 2.0}};
  CHECK_THAT(error_of(room_with(green_object(), {{"spots", {spot}}})),
             Catch::Contains("render.lighting.spots[0].radius_m"));
  json dark = spot;
  dark["radius_m"] = 1.0;
  dark["gain"] = -1.0;
  CHECK_THAT(error_of(room_with(green_object(), {{"spots", {spot, dark}}})),
             Catch::Contains("render.lighting.spots[0].radius_m"));
  CHECK_THAT(error_of(room_with(green_object(), {{"spots", {dark}}})),
             Catch::Contains("render.lighting.spots[0].gain"));
}

TEST_CASE("a negative noise_sigma is an error naming the key", "[world][picture]") {
  CHECK_THAT(error_of(room_with(green_object(), {{"noise_sigma", -1.0}})),
             Catch::Contains("render.lighting.noise_sigma"));
  CHECK_THAT(error_of(room_with(green_object(), {{"noise_sigma", 300.0}})),
             Catch::Contains("render.lighting.noise_sigma"));
}
