#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "semvtr/core/config.hpp"

using namespace semvtr;

TEST_CASE("a configuration survives a JSON round trip", "[config]") {
  Config c = Config::named("paper");
  c.matcher.window = 7;
  c.filter.ignore_classes = {"person"};
  c.flicker.min_seen = 3;
  c.controller.heading_gain = 0.4;
  const Config back = config_from_json(to_json(c));
  CHECK(back.profile == "paper");
  CHECK(back.matcher.window == 7);
  CHECK(back.flicker.min_seen == 3);
  CHECK(back.controller.heading_gain == 0.4);
  CHECK(back.filter.ignore_classes == std::vector<std::string>{"person"});
  CHECK(back.similarity.scene_score == SceneScore::best_match);
  CHECK(to_json(back) == to_json(c));
}

TEST_CASE("the paper profile carries the authors' values", "[config]") {
  const Config p = Config::named("paper");
  CHECK(p.matcher.window == 5);
  CHECK(p.matcher.velocity_min == -2.0);
  CHECK(p.matcher.velocity_max == 4.0);
  CHECK(p.controller.compare_window == 30);
  CHECK(p.controller.lookahead_window == 70);
  CHECK(p.filter.min_confidence == Approx(0.55f));
}

TEST_CASE("missing keys keep the profile's values", "[config]") {
  const Config c = config_from_json(nlohmann::json{{"profile", "paper"}, {"matcher", {{"window", 9}}}});
  CHECK(c.matcher.window == 9);
  CHECK(c.matcher.velocity_step == 0.25);
}

TEST_CASE("an unknown key is an error that names it", "[config]") {
  const auto j = nlohmann::json{{"matcher", {{"windwo", 9}}}};
  CHECK_THROWS_WITH(config_from_json(j), Catch::Contains("matcher.windwo"));
  CHECK_THROWS_WITH(config_from_json(nlohmann::json{{"matchr", {}}}), Catch::Contains("matchr"));
}

TEST_CASE("a wrong type is an error that names the key", "[config]") {
  CHECK_THROWS_WITH(config_from_json(nlohmann::json{{"matcher", {{"window", "ten"}}}}),
                    Catch::Contains("matcher.window"));
  CHECK_THROWS_WITH(config_from_json(nlohmann::json{{"controller", {{"decouple", 1}}}}),
                    Catch::Contains("controller.decouple"));
}

TEST_CASE("an out-of-range value is refused", "[config]") {
  CHECK_THROWS_WITH(config_from_json(nlohmann::json{{"matcher", {{"window", 0}}}}),
                    Catch::Contains("matcher.window"));
}

TEST_CASE("an unknown profile is refused with the known names", "[config]") {
  CHECK_THROWS_WITH(Config::named("fast"), Catch::Contains("default, paper"));
}
