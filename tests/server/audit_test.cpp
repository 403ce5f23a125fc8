// GET /api/routes/{id}/audit and the repeat's audit confirmation, over real sockets on 127.0.0.1.

#include <sys/wait.h>

#include <cstdio>
#include <fstream>

#include <catch2/catch.hpp>

#include "semvtr/storage/route_store.hpp"
#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using nlohmann::json;

namespace {

// 100 keyframes of three objects each on their own cell of a 40 px grid (unlike each other);
// with `repeated`, 70-79 are seen exactly as 0-9: a severe look-alike 70 keyframes apart.
Route grid_route(bool repeated) {
  Route r;
  r.name = "grid";
  r.camera = {856, 480};
  for (int k = 0; k < 100; ++k) {
    Keyframe kf;
    kf.timestamp_s = 0.18 * k;
    const int cell = repeated && k >= 70 && k < 80 ? k - 70 : k;
    const int column = cell % 20, row = cell / 20;  // a grid of 20 columns
    const float x = 20.0f + 40.0f * static_cast<float>(column), y = 20.0f + 40.0f * static_cast<float>(row);
    for (int c : {56, 39, 41}) kf.scene.objects.push_back({c, "object", {x - 5, y - 5, x + 5, y + 5}, 0.9f});
    r.keyframes.push_back(std::move(kf));
  }
  return r;
}

void save(const TestServer& s, const std::string& id, bool repeated) {
  RouteStore(s.dir.path / "data").save(id, grid_route(repeated), json::object());
}

}  // namespace

TEST_CASE("the audit of a route lists its look-alike stretches and serves the matrix", "[server][audit]") {
  TestServer s;
  save(s, "twice", true);
  const auto r = http(s.port(), "GET", "/api/routes/twice/audit", s.obs());
  REQUIRE(r.status == 200);
  const json a = r.json();
  CHECK(a["route"] == "twice");
  CHECK(a["readable"] == true);
  CHECK(a["keyframes"] == 100);
  CHECK(a["worst"] == "severe");
  json found;
  for (const auto& f : a["findings"])
    if (f["kind"] == "look_alike" && f["keyframes"][0] <= 0 && f["keyframes"][1] >= 9 && f["like"][0] <= 70 &&
        f["like"][1] >= 79)
      found = f;
  REQUIRE(found.is_object());
  CHECK(found["severity"] == "severe");
  const std::string action = found["action"];
  CHECK(action.find("landmark") != std::string::npos);
  CHECK(a["matrix"]["cells"] == 100);
  CHECK(a["matrix"]["values"].size() == 100 * 100);
  CHECK(a["matrix"]["values"][0] == 255);  // keyframe 0 against itself
}

TEST_CASE("the audit of an unknown route is a 404 naming it, a bad id a 400", "[server][audit]") {
  TestServer s;
  const auto r = http(s.port(), "GET", "/api/routes/no-such-route/audit", s.obs());
  CHECK(r.status == 404);
  CHECK(r.json()["error"]["message"].get<std::string>().find("no-such-route") != std::string::npos);
  CHECK(http(s.port(), "GET", "/api/routes/.hidden/audit", s.obs()).status == 400);
  CHECK(http(s.port(), "GET", "/api/routes/x/audit?profile=nope", s.obs()).status == 400);
}

TEST_CASE("the audit of a route whose files are corrupt is a report of what cannot be read", "[server][audit]") {
  TestServer s;
  save(s, "broken", false);
  std::ofstream(s.dir.path / "data" / "routes" / "broken" / "manifest.json", std::ios::trunc) << "{not json";
  const auto r = http(s.port(), "GET", "/api/routes/broken/audit", s.obs());
  REQUIRE(r.status == 200);
  const json a = r.json();
  CHECK(a["readable"] == false);
  CHECK(a["worst"] == "severe");
  REQUIRE(a["findings"].size() == 1);
  CHECK(a["findings"][0]["kind"] == "unreadable");
  CHECK(a["findings"][0]["what"].get<std::string>().find("manifest") != std::string::npos);
  CHECK(http(s.port(), "GET", "/api/status", s.obs()).status == 200);
}

TEST_CASE("the audit of a route with a damaged record reports the damage beside its findings", "[server][audit]") {
  TestServer s;
  save(s, "torn", false);
  const auto bin = s.dir.path / "data" / "routes" / "torn" / "keyframes.bin";
  std::filesystem::resize_file(bin, std::filesystem::file_size(bin) - 3);  // the last record torn
  const json a = http(s.port(), "GET", "/api/routes/torn/audit", s.obs()).json();
  CHECK(a["readable"] == true);
  CHECK(a["keyframes"] == 99);
  CHECK(a["torn_tail"].is_string());
}

TEST_CASE("a repeat asking for the audit is refused with the findings when one is severe", "[server][audit][repeat]") {
  TestServer s;
  save(s, "twice", true);
  const auto refused = http(s.port(), "POST", "/api/repeat", s.op(), R"({"route": "twice", "confirm_audit": false})");
  REQUIRE(refused.status == 409);
  const json body = refused.json();
  CHECK(body["error"]["code"] == "audit_unconfirmed");
  CHECK(body["error"]["message"].get<std::string>().find("confirm_audit") != std::string::npos);
  CHECK(body["audit"]["worst"] == "severe");
  CHECK(!body["audit"]["findings"].empty());
  CHECK(http(s.port(), "GET", "/api/status", s.obs()).json()["mission"]["route"].is_null());  // nothing started
}

TEST_CASE("a confirmed repeat of a severe route starts", "[server][audit][repeat]") {
  TestServer s;
  save(s, "twice", true);
  CHECK(http(s.port(), "POST", "/api/repeat", s.op(), R"({"route": "twice", "confirm_audit": true})").status == 200);
  CHECK(http(s.port(), "POST", "/api/stop", s.op()).status == 200);
}

TEST_CASE("a repeat without confirm_audit starts as before the audit", "[server][audit][repeat]") {
  TestServer s;
  save(s, "twice", true);
  CHECK(http(s.port(), "POST", "/api/repeat", s.op(), R"({"route": "twice"})").status == 200);
  CHECK(http(s.port(), "POST", "/api/stop", s.op()).status == 200);
}

TEST_CASE("a repeat asking for the audit of a route without severe findings starts", "[server][audit][repeat]") {
  TestServer s;
  save(s, "once", false);
  CHECK(http(s.port(), "POST", "/api/repeat", s.op(), R"({"route": "once", "confirm_audit": false})").status == 200);
  CHECK(http(s.port(), "POST", "/api/stop", s.op()).status == 200);
  CHECK(http(s.port(), "POST", "/api/repeat", s.op(), R"({"route": "once", "confirm_audit": 1})").status == 400);
}

namespace {

// `semvtr ARGS` with stderr joined: its exit status and output.
std::pair<int, std::string> run_semvtr(const std::string& args) {
  FILE* pipe = popen((std::string(SEMVTR_BINARY) + " " + args + " 2>&1").c_str(), "r");
  REQUIRE(pipe);
  std::string out;
  char buf[4096];
  while (std::size_t got = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, got);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace

TEST_CASE("semvtr route audit prints the findings and exits 3 on a severe one", "[audit][cli]") {
  TempDir dir;
  RouteStore store(dir.path);
  store.save("twice", grid_route(true), json::object());
  store.save("once", grid_route(false), json::object());
  const auto [status, text] = run_semvtr("route audit twice --data " + dir.path.string());
  CHECK(status == 3);
  CHECK(text.find("severe look_alike 0-") != std::string::npos);
  const auto [clean, clean_text] = run_semvtr("route audit once --json --data " + dir.path.string());
  CHECK(clean == 0);
  const json a = json::parse(clean_text);
  CHECK(a["route"] == "once");
  CHECK(a["findings"].empty());
  const auto [missing, missing_text] = run_semvtr("route audit nope --data " + dir.path.string());
  CHECK(missing != 0);
  CHECK(missing != 3);
  CHECK(missing_text.find("nope") != std::string::npos);
}
