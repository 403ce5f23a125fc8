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

TEST_CASE("the camera's lens is a section of its own", "[config]") {
  const Config c = config_from_json(nlohmann::json{{"lens", {{"hfov_deg", 90.0}, {"pitch_deg", -5.0}}}});
  CHECK(c.lens.hfov_deg == 90.0);
  CHECK(c.lens.pitch_deg == -5.0);
  CHECK(to_json(c)["lens"] == nlohmann::json{{"hfov_deg", 90.0}, {"pitch_deg", -5.0}});
  CHECK_FALSE(to_json(c)["controller"].contains("camera_hfov_deg"));
  CHECK_THROWS_WITH(config_from_json(nlohmann::json{{"lens", {{"hfov_deg", 180.0}}}}),
                    Catch::Contains("lens.hfov_deg"));
}

TEST_CASE("a configuration saved with the lens in the controller's section reads the same", "[config]") {
  // As recorded flights carry them: controller.camera_hfov_deg and camera_pitch_deg.
  const Config c = config_from_json(
      nlohmann::json{{"controller", {{"camera_hfov_deg", 70.0}, {"camera_pitch_deg", -3.0}, {"gain", 6.0}}}});
  CHECK(c.lens.hfov_deg == 70.0);
  CHECK(c.lens.pitch_deg == -3.0);
  CHECK(c.controller.gain == 6.0);
  CHECK_THROWS_WITH(
      config_from_json(nlohmann::json{{"controller", {{"camera_hfov_deg", 70.0}}}, {"lens", {{"hfov_deg", 80.0}}}}),
      Catch::Contains("controller.camera_hfov_deg: moved to lens.hfov_deg"));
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
  CHECK_THROWS_WITH(config_from_json(nlohmann::json{{"matcher", {{"window", 0}}}}), Catch::Contains("matcher.window"));
}

TEST_CASE("an unknown profile is refused with the known names", "[config]") {
  CHECK_THROWS_WITH(Config::named("fast"), Catch::Contains("default, paper"));
}

TEST_CASE("a velocity step that would search too many velocities is refused naming the key", "[config][bounds]") {
  // (2.0 - 0.5) / 1e-7 + 1: 15 million velocities.
  CHECK_THROWS_WITH(config_from_json(nlohmann::json{{"matcher", {{"velocity_step", 1e-7}}}}),
                    Catch::Contains("matcher.velocity_step") && Catch::Contains("at most 1000"));
  // (2.0 - 0.5) / 0.0015 + 1 = 1001 velocities; / 0.002 + 1 = 751.
  CHECK_THROWS(config_from_json(nlohmann::json{{"matcher", {{"velocity_step", 0.0015}}}}));
  CHECK(config_from_json(nlohmann::json{{"matcher", {{"velocity_step", 0.002}}}}).matcher.velocity_step == 0.002);
}

TEST_CASE("velocities far beyond a route's keyframes are refused naming the key", "[config][bounds]") {
  CHECK_THROWS_WITH(config_from_json(nlohmann::json{{"matcher", {{"velocity_max", 1e9}, {"velocity_step", 1e7}}}}),
                    Catch::Contains("matcher.velocity_max"));
  CHECK_THROWS_WITH(config_from_json(nlohmann::json{{"matcher", {{"velocity_min", -1e9}, {"velocity_step", 1e7}}}}),
                    Catch::Contains("matcher.velocity_min"));
}

TEST_CASE("a window whose lines span too many keyframes is refused naming the key", "[config][bounds]") {
  // (2.0 - 0.5) * 200 = 300 keyframes is fine; (100 - -100) * 11 = 2200 is not.
  CHECK(config_from_json(nlohmann::json{{"matcher", {{"window", 200}}}}).matcher.window == 200);
  CHECK_THROWS_WITH(
      config_from_json(nlohmann::json{
          {"matcher", {{"velocity_min", -100}, {"velocity_max", 100}, {"velocity_step", 1}, {"window", 11}}}}),
      Catch::Contains("matcher.window") && Catch::Contains("2000 keyframes"));
}

TEST_CASE("keyframe counts that would overflow an index are refused naming the key", "[config][bounds]") {
  for (const auto& [section, key] :
       std::vector<std::pair<std::string, std::string>>{{"matcher", "exclusion_radius"},
                                                        {"matcher", "plateau_radius"},
                                                        {"matcher", "local_radius"},
                                                        {"matcher", "prior_history"},
                                                        {"matcher", "experience_align_radius"},
                                                        {"matcher", "experience_probe_every"},
                                                        {"controller", "compare_window"},
                                                        {"controller", "lookahead_window"},
                                                        {"controller", "heading_lead_keyframes"},
                                                        {"controller", "lateral_reference_keyframes"},
                                                        {"mission", "end_keyframes"},
                                                        {"mission", "end_hold_keyframes"},
                                                        {"mission", "recover_lead_keyframes"},
                                                        {"mission", "end_approach_keyframes"}}) {
    INFO(section << "." << key);
    CHECK_THROWS_WITH(config_from_json(nlohmann::json{{section, {{key, 2147483647}}}}),
                      Catch::Contains(section + "." + key) && Catch::Contains("must be within"));
  }
}

TEST_CASE("an integer beyond int is refused, not wrapped", "[config][bounds]") {
  // 2^32 + 10 would wrap to a window of 10.
  CHECK_THROWS_WITH(config_from_json(nlohmann::json{{"matcher", {{"window", 4294967306LL}}}}),
                    Catch::Contains("matcher.window"));
}

TEST_CASE("a number beyond a float key's range is refused", "[config][bounds]") {
  CHECK_THROWS_WITH(config_from_json(nlohmann::json{{"similarity", {{"alpha", 1e300}}}}),
                    Catch::Contains("similarity.alpha"));
}

TEST_CASE("both profiles and their values pass the bounds unchanged", "[config][bounds]") {
  for (const char* name : {"default", "paper"}) {
    INFO(name);
    const Config c = Config::named(name);
    CHECK(to_json(config_from_json(to_json(c))) == to_json(c));
  }
  CHECK(Config::named("paper").mission.end_approach_keyframes == 1 << 30);
}
