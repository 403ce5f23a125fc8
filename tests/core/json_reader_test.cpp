#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "semvtr/core/json_reader.hpp"

using namespace semvtr;
using nlohmann::json;

namespace {

// The message of the error `read` throws, or "" when it throws none.
template <class Read> std::string error_of(Read read) {
  try {
    read();
  } catch (const JsonError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a wrong type names the key path and the value given", "[json_reader]") {
  const json j = {{"controller", {{"heading_gain", "x"}}}};
  const JsonReader controller = JsonReader(j).at("controller");
  double gain = 0;
  CHECK(error_of([&] { controller.read("heading_gain", gain); }) ==
        "controller.heading_gain: expected a number, got \"x\"");
}

TEST_CASE("a value out of range names the range", "[json_reader]") {
  const json j = {{"heading_gain", 12.5}};
  double gain = 0;
  CHECK(error_of([&] { JsonReader(j, "controller").read("heading_gain", gain, Range::within(0, 10)); }) ==
        "controller.heading_gain: must be within 0..10, got 12.5");
}

TEST_CASE("open bounds are written as an interval, one-sided ones as a comparison", "[json_reader]") {
  CHECK(Range::above(0, 20).text() == "must be within (0, 20]");
  CHECK(Range::within_below(0, 1).text() == "must be within [0, 1)");
  CHECK(Range::above(0).text() == "must be > 0");
  CHECK(Range::at_least(1).text() == "must be >= 1");
  CHECK(Range::within(5, 100).because("the drone expects 25..50").text() ==
        "must be within 5..100 (the drone expects 25..50)");
}

TEST_CASE("a bound is included or excluded as its range says", "[json_reader]") {
  CHECK(Range::within(0, 1).contains(0));
  CHECK(Range::within(0, 1).contains(1));
  CHECK_FALSE(Range::above(0, 1).contains(0));
  CHECK_FALSE(Range::within_below(0, 1).contains(1));
  CHECK(Range::within_below(0, 1).contains(0.999));
}

TEST_CASE("a key nothing looked up is rejected naming it", "[json_reader]") {
  const json j = {{"window", 5}, {"windwo", 9}};
  const JsonReader matcher(j, "matcher");
  int window = 0;
  matcher.read("window", window);
  CHECK(error_of([&] { matcher.reject_unknown(); }) == "matcher.windwo: unknown key");
}

TEST_CASE("a key looked up but absent is known, not unknown", "[json_reader]") {
  const json j = {{"window", 5}};
  const JsonReader matcher(j, "matcher");
  int window = 0, radius = 3;
  matcher.read("window", window);
  matcher.read("radius", radius);
  CHECK_NOTHROW(matcher.reject_unknown());
}

TEST_CASE("a nested key's path is spelled a.b.c", "[json_reader]") {
  const json j = {{"a", {{"b", {{"c", true}}}}}};
  const JsonReader c = JsonReader(j).at("a").at("b").at("c");
  CHECK(c.path() == "a.b.c");
  CHECK(error_of([&] { c.number(); }) == "a.b.c: expected a number, got true");
}

TEST_CASE("an array element's path is spelled objects[3].size", "[json_reader]") {
  const json j = {{"objects", json::array({{}, {}, {}, {{"size", "big"}}})}};
  const JsonReader objects = JsonReader(j).at("objects");
  REQUIRE(objects.size() == 4);
  CHECK(error_of([&] { objects.at(3).at("size").number(); }) == "objects[3].size: expected a number, got \"big\"");
}

TEST_CASE("a missing optional key keeps the field's default", "[json_reader]") {
  const json j = json::object();
  const JsonReader r(j);
  double gain = 0.25;
  std::string name = "lab";
  r.read("gain", gain, Range::within(0, 10));
  r.read("name", name);
  CHECK(gain == 0.25);
  CHECK(name == "lab");
}

TEST_CASE("a missing required key says it is missing", "[json_reader]") {
  const json j = {{"teach", json::object()}};
  CHECK(error_of([&] { JsonReader(j).at("teach").at("path"); }) == "teach.path: missing");
}

TEST_CASE("the origin starts the message and the top level is named", "[json_reader]") {
  const json j = 4;
  CHECK(error_of([&] { JsonReader(j, "", "w.json").object(); }) == "w.json: (top level): expected an object, got 4");
}

TEST_CASE("an integer beyond int is refused with int's range, not wrapped", "[json_reader]") {
  const json j = {{"window", 4294967306LL}};  // 2^32 + 10 would wrap to 10
  int window = 0;
  CHECK(error_of([&] { JsonReader(j).read("window", window); }) ==
        "window: must be within -2147483648..2147483647, got 4294967306");
  CHECK(window == 0);
}

TEST_CASE("a fraction is not an integer", "[json_reader]") {
  const json j = {{"window", 2.5}};
  int window = 0;
  CHECK(error_of([&] { JsonReader(j).read("window", window); }) == "window: expected an integer, got 2.5");
}

TEST_CASE("a number beyond a float's range is refused for a float field", "[json_reader]") {
  const json j = {{"alpha", 1e300}};
  float alpha = 1;
  CHECK_THAT(error_of([&] { JsonReader(j).read("alpha", alpha); }),
             Catch::StartsWith("alpha: must be within -3.40282e+38.."));
}

TEST_CASE("a choice lists the names it takes", "[json_reader]") {
  enum class Facing { camera, yaw };
  constexpr std::array<std::pair<Facing, const char*>, 2> kNames = {{{Facing::camera, "camera"}, {Facing::yaw, "yaw"}}};
  Facing f = Facing::camera;
  const json yaw = {{"facing", "yaw"}};
  JsonReader(yaw).read("facing", f, kNames);
  CHECK(f == Facing::yaw);
  const json sideways = {{"facing", "sideways"}};
  CHECK(error_of([&] { JsonReader(sideways).read("facing", f, kNames); }) ==
        "facing: expected \"camera\" or \"yaw\", got \"sideways\"");
}

TEST_CASE("an array of strings refuses any other element", "[json_reader]") {
  const json j = {{"ignore_classes", {"person", 3}}};
  std::vector<std::string> ignore;
  CHECK(error_of([&] { JsonReader(j, "filter").read("ignore_classes", ignore); }) ==
        "filter.ignore_classes: expected an array of strings, got [\"person\",3]");
}

TEST_CASE("a check across fields fails at the key it names", "[json_reader]") {
  const json j = json::object();
  CHECK(error_of([&] { JsonReader(j, "bebop").check(false, "command_fresh_ms", "must exceed pcmd_interval_ms"); }) ==
        "bebop.command_fresh_ms: must exceed pcmd_interval_ms");
  CHECK_NOTHROW(JsonReader(j, "bebop").check(true, "command_fresh_ms", "unused"));
}

TEST_CASE("a reader's error is an invalid_argument and carries the path", "[json_reader]") {
  const json j = {{"fps", "thirty"}};
  try {
    JsonReader(j, "camera").at("fps").number();
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    const auto* error = dynamic_cast<const JsonError*>(&e);
    REQUIRE(error);
    CHECK(error->path() == "camera.fps");
  }
}
