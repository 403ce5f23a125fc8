// A route's experiences over HTTP: listed with their date, conditions and use; deleted one by
// one by the operator; a corrupt one is listed as a problem, never a server fault.

#include <catch2/catch.hpp>

#include <fstream>

#include "detail/wire_codec.hpp"
#include "semvtr/storage/route_store.hpp"
#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using nlohmann::json;

namespace {

// A two-keyframe route "hall" with one experience, written straight into the server's store.
std::string hall_with_experience(const TestServer& s) {
  RouteStore store(s.dir.path / "data");
  Route r;
  r.name = "Hall";
  r.camera = {320, 240};
  Keyframe k;
  k.scene.objects.push_back({56, "chair", {10, 10, 50, 80}, 0.9f});
  r.keyframes = {k, k};
  store.save("hall", r, json::object());
  Experience e;
  e.keyframes = {k, Keyframe{}};
  return store.keep_experience("hall", e, {{"lights", "off"}}).id;
}

}  // namespace

TEST_CASE("a route's experiences are listed with their conditions and matched keyframes", "[server][experience]") {
  TestServer s;
  const std::string id = hall_with_experience(s);
  const auto r = http(s.port(), "GET", "/api/routes/hall/experiences", s.obs());
  REQUIRE(r.status == 200);
  const json listed = r.json()["experiences"];
  REQUIRE(listed.size() == 1);
  CHECK(listed[0]["id"] == id);
  CHECK(listed[0]["conditions"] == json{{"lights", "off"}});
  CHECK(listed[0]["keyframe_count"] == 2);
  CHECK(listed[0]["matched_keyframes"] == 1);
  CHECK(r.json()["problems"].empty());
  CHECK(http(s.port(), "GET", "/api/routes/nowhere/experiences", s.obs()).status == 404);
}

TEST_CASE("the operator deletes an experience, an observer cannot, twice is 404", "[server][experience]") {
  TestServer s;
  const std::string id = hall_with_experience(s);
  CHECK(http(s.port(), "DELETE", "/api/routes/hall/experiences/" + id, s.obs()).status == 403);
  CHECK(http(s.port(), "DELETE", "/api/routes/hall/experiences/" + id, s.op()).status == 200);
  CHECK(http(s.port(), "GET", "/api/routes/hall/experiences", s.obs()).json()["experiences"].empty());
  CHECK(http(s.port(), "DELETE", "/api/routes/hall/experiences/" + id, s.op()).status == 404);
}

TEST_CASE("an experience whose info is not JSON is listed as a problem", "[server][experience]") {
  TestServer s;
  const std::string id = hall_with_experience(s);
  std::ofstream(s.dir.path / "data" / "routes" / "hall" / "experiences" / (id + ".json")) << "{oops";
  const auto r = http(s.port(), "GET", "/api/routes/hall/experiences", s.obs());
  REQUIRE(r.status == 200);
  CHECK(r.json()["experiences"].empty());
  REQUIRE(r.json()["problems"].size() == 1);
}

TEST_CASE("the match message names the experience that matched, null for the teach", "[server][experience]") {
  Route route;
  Keyframe k;
  k.scene.objects.push_back({56, "chair", {10, 10, 50, 80}, 0.9f});
  route.keyframes = {k, k};
  route.experiences.push_back({"exp-1", {k, Keyframe{}}});
  RepeatStep step;
  step.match = MatchResult{};
  step.match->index = {0};
  step.match->experience = 0;
  CHECK(server::detail::match_json(step, route, "hall", SimilarityConfig{})["experience"] == "exp-1");
  step.match->experience = -1;
  CHECK(server::detail::match_json(step, route, "hall", SimilarityConfig{})["experience"].is_null());
}

TEST_CASE("keeping the last repeat needs a finished one of that route, and the operator", "[server][experience]") {
  TestServer s;
  hall_with_experience(s);
  CHECK(http(s.port(), "POST", "/api/routes/hall/experiences", s.obs(), "{}").status == 403);
  const auto none = http(s.port(), "POST", "/api/routes/hall/experiences", s.op(), "{}");
  CHECK(none.status == 409);
  CHECK(none.json()["error"]["message"] == "no finished repeat of route hall to keep (or it was kept already)");
  CHECK(http(s.port(), "POST", "/api/routes/nowhere/experiences", s.op(), "{}").status == 404);
  CHECK(http(s.port(), "GET", "/api/status", s.obs()).json()["mission"]["experience_to_keep"] == false);
  CHECK(http(s.port(), "GET", "/api/routes/hall/experiences", s.obs()).json()["experiences"].size() == 1);
}
