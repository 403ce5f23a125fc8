// The REST API over real sockets on 127.0.0.1: authentication, refusals of bad input with
// messages, the OpenAPI document, static files.

#include <sys/stat.h>

#include <fstream>
#include <set>

#include <catch2/catch.hpp>

#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using nlohmann::json;

namespace {

// A 4xx with the error shape and a message, and the server still answers afterwards.
void check_refusal(const HttpResult& r, int status, const TestServer& s) {
  CHECK(r.status == status);
  const json body = r.json();
  REQUIRE(body.contains("error"));
  CHECK(body["error"]["code"].is_string());
  CHECK(!body["error"]["message"].get<std::string>().empty());
  CHECK(http(s.port(), "GET", "/api/status", s.obs()).status == 200);
}

}  // namespace

TEST_CASE("status needs a token", "[server][auth]") {
  TestServer s;
  check_refusal(http(s.port(), "GET", "/api/status"), 401, s);
  check_refusal(http(s.port(), "GET", "/api/status", "Bearer wrong-token-0123456789"), 401, s);
}

TEST_CASE("an observer may read but not control", "[server][auth]") {
  TestServer s;
  CHECK(http(s.port(), "GET", "/api/routes", s.obs()).status == 200);
  check_refusal(http(s.port(), "POST", "/api/drone/takeoff", s.obs()), 403, s);
  check_refusal(http(s.port(), "POST", "/api/teach", s.obs(), R"({"name":"x"})"), 403, s);
}

TEST_CASE("whoami names the role of the token", "[server][auth]") {
  TestServer s;
  CHECK(http(s.port(), "GET", "/api/whoami", s.op()).json()["role"] == "operator");
  CHECK(http(s.port(), "GET", "/api/whoami", s.obs()).json()["role"] == "observer");
}

TEST_CASE("the printed URL sets the token cookie and leaves the address bar", "[server][auth]") {
  TestServer s;
  const auto r = http(s.port(), "GET", "/?token=" + s.server->observer_token());
  CHECK(r.status == 303);
  CHECK(r.headers.at("location") == "/");
  const std::string cookie = r.headers.at("set-cookie");
  CHECK(cookie.find("semvtr_token=" + s.server->observer_token()) == 0);
  CHECK(cookie.find("HttpOnly") != std::string::npos);
  CHECK(http(s.port(), "GET", "/api/whoami", "", "", {{"Cookie", "semvtr_token=" + s.server->observer_token()}})
            .json()["role"] == "observer");
}

TEST_CASE("the token redirect never leaves the origin", "[server][auth][redirect]") {
  TestServer s;
  const std::string token = "?token=" + s.server->observer_token();
  for (const auto& [target, location] :
       std::vector<std::pair<std::string, std::string>>{{"//evil.example/x", "/evil.example/x"},
                                                        {"///evil.example/x", "/evil.example/x"},
                                                        {"/\\evil.example/x", "/evil.example/x"},
                                                        {"/\\/evil.example", "/evil.example"},
                                                        {"/js/app.js", "/js/app.js"},
                                                        {"/a\xff", "/"}}) {
    const std::string answer = raw_exchange(s.port(), "GET " + target + token +
                                                          " HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                                          "Connection: close\r\n\r\n");
    INFO(target);
    CHECK(answer.rfind("HTTP/1.1 303", 0) == 0);
    CHECK(answer.find("\r\nLocation: " + location + "\r\n") != std::string::npos);
  }
}

TEST_CASE("a cookie-authenticated request from another origin is refused", "[server][auth]") {
  TestServer s;
  const Headers h = {{"Cookie", "semvtr_token=" + s.server->operator_token()}, {"Origin", "http://evil.example"}};
  check_refusal(http(s.port(), "POST", "/api/stop", "", "", h), 403, s);
}

TEST_CASE("the tokens file is private to the user", "[server][auth]") {
  TestServer s;
  struct stat st {};
  REQUIRE(::stat((s.dir.path / "data" / "server" / "tokens.json").c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0600);
}

TEST_CASE("a stale temporary tokens file neither stops the start nor stays", "[server][auth][tokens]") {
  TempDir dir;
  const auto folder = dir.path / "data" / "server";
  std::filesystem::create_directories(folder);
  std::ofstream(folder / "tokens.json.tmp") << "{\"operator\": \"torn";
  ::chmod((folder / "tokens.json.tmp").c_str(), 0444);
  server::Server s(test_config(dir.path), std::make_shared<FakeVehicle>());
  CHECK(s.operator_token().size() == 64);
  CHECK_FALSE(std::filesystem::exists(folder / "tokens.json.tmp"));
  struct stat st {};
  REQUIRE(::stat((folder / "tokens.json").c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0600);
}

TEST_CASE("a stale temporary tokens file beside the tokens is swept", "[server][auth][tokens]") {
  TempDir dir;
  const auto folder = dir.path / "data" / "server";
  std::string first;
  {
    server::Server a(test_config(dir.path), std::make_shared<FakeVehicle>());
    first = a.operator_token();
  }
  std::ofstream(folder / "tokens.json.tmp") << "{";
  server::Server b(test_config(dir.path), std::make_shared<FakeVehicle>());
  CHECK(b.operator_token() == first);
  CHECK_FALSE(std::filesystem::exists(folder / "tokens.json.tmp"));
}

TEST_CASE("malformed JSON is a 400 with a message", "[server][input]") {
  TestServer s;
  check_refusal(http(s.port(), "POST", "/api/teach", s.op(), "{\"name\": "), 400, s);
  check_refusal(http(s.port(), "POST", "/api/teach", s.op(), "[1, 2]"), 400, s);
}

TEST_CASE("a wrong type is a 400 naming the field", "[server][input]") {
  TestServer s;
  const auto r = http(s.port(), "POST", "/api/teach", s.op(), R"({"name": 42})");
  check_refusal(r, 400, s);
  CHECK(r.json()["error"]["message"].get<std::string>().find("name") != std::string::npos);
}

TEST_CASE("an unknown field is a 400 naming it", "[server][input]") {
  TestServer s;
  const auto r = http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "a", "pilott": "manual"})");
  check_refusal(r, 400, s);
  CHECK(r.json()["error"]["message"].get<std::string>().find("pilott") != std::string::npos);
}

TEST_CASE("a body that is not JSON content is a 415", "[server][input]") {
  TestServer s;
  check_refusal(http(s.port(), "POST", "/api/teach", s.op(), R"({"name":"a"})", {{"Content-Type", "text/plain"}}), 415,
                s);
}

TEST_CASE("a huge body is a 413 and the server keeps serving", "[server][input]") {
  TestServer s;
  const std::string body(1 << 20, 'x');
  const std::string request = "POST /api/teach HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: " + s.op() +
                              "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
                              "\r\n\r\n" + body;
  const std::string answer = raw_exchange(s.port(), request);
  CHECK(answer.rfind("HTTP/1.1 413", 0) == 0);
  CHECK(answer.find("payload_too_large") != std::string::npos);
  CHECK(http(s.port(), "GET", "/api/status", s.obs()).status == 200);
}

TEST_CASE("a request that is not HTTP is a 400", "[server][input]") {
  TestServer s;
  const std::string answer = raw_exchange(s.port(), "HELLO\x01\x02 what\r\n\r\n");
  CHECK(answer.rfind("HTTP/1.1 400", 0) == 0);
  CHECK(http(s.port(), "GET", "/api/status", s.obs()).status == 200);
}

TEST_CASE("bad route ids are a 400, unknown ones a 404", "[server][input]") {
  TestServer s;
  check_refusal(http(s.port(), "GET", "/api/routes/..%2Fetc", s.obs()), 400, s);
  check_refusal(http(s.port(), "GET", "/api/routes/%2e%2e", s.obs()), 400, s);
  check_refusal(http(s.port(), "GET", "/api/routes/.hidden", s.obs()), 400, s);
  check_refusal(http(s.port(), "GET", "/api/routes/no-such-route", s.obs()), 404, s);
  check_refusal(http(s.port(), "GET", "/api/routes/no-such-route/keyframes/x", s.obs()), 400, s);
  check_refusal(http(s.port(), "POST", "/api/repeat", s.op(), R"({"route": "no-such-route"})"), 404, s);
  check_refusal(http(s.port(), "POST", "/api/repeat", s.op(), R"({"route": "../x"})"), 400, s);
}

TEST_CASE("bytes that are not UTF-8 in a path are answered with U+FFFD in the message", "[server][input][utf8]") {
  TestServer s;
  const std::string replacement = "\xEF\xBF\xBD";
  for (const std::string target : {"/api/routes/%FF", "/api/routes/x/keyframes/%FF", "/api/config?profile=%FF"}) {
    INFO(target);
    const auto r = http(s.port(), "GET", target, s.obs());
    check_refusal(r, 400, s);
    CHECK(r.json()["error"]["message"].get<std::string>().find(replacement) != std::string::npos);
  }
}

TEST_CASE("a raw byte that is not UTF-8 in a WebSocket target is a 404", "[server][input][utf8]") {
  TestServer s;
  const std::string answer =
      raw_exchange(s.port(),
                   "GET /\xff HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                   "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n");
  CHECK(answer.rfind("HTTP/1.1 404", 0) == 0);
  CHECK(answer.find("no WebSocket at /\xEF\xBF\xBD") != std::string::npos);
  CHECK(http(s.port(), "GET", "/api/status", s.obs()).status == 200);
}

TEST_CASE("an unknown config key in a repeat is a 400 naming it", "[server][input]") {
  TestServer s;
  // The key check comes before the route lookup.
  const auto r =
      http(s.port(), "POST", "/api/repeat", s.op(), R"({"route": "r", "config": {"matcher": {"windoww": 3}}})");
  check_refusal(r, 400, s);
  CHECK(r.json()["error"]["message"].get<std::string>().find("windoww") != std::string::npos);
}

TEST_CASE("a repeat's config patch that would search millions of velocities is a 400 naming the key",
          "[server][input][config]") {
  TestServer s;
  // The config check comes before the route lookup: a sensible patch reaches it (404).
  const auto r = http(s.port(), "POST", "/api/repeat", s.op(),
                      R"({"route": "no-such-route", "config": {"matcher": {"velocity_step": 1e-7}}})");
  check_refusal(r, 400, s);
  CHECK(r.json()["error"]["message"].get<std::string>().find("matcher.velocity_step") != std::string::npos);
  check_refusal(http(s.port(), "POST", "/api/repeat", s.op(),
                     R"({"route": "no-such-route", "config": {"matcher": {"velocity_step": 0.25}}})"),
                404, s);
}

TEST_CASE("unknown paths are 404 and wrong methods 405", "[server][input]") {
  TestServer s;
  check_refusal(http(s.port(), "GET", "/api/nothing", s.obs()), 404, s);
  const auto r = http(s.port(), "DELETE", "/api/status", s.op());
  check_refusal(r, 405, s);
  CHECK(r.headers.at("allow") == "GET");
}

TEST_CASE("the world map is 404 without a simulator", "[server]") {
  TestServer s;
  check_refusal(http(s.port(), "GET", "/api/world", s.obs()), 404, s);
}

TEST_CASE("the OpenAPI document lists exactly the served routes", "[server][openapi]") {
  TestServer s;
  const json doc = http(s.port(), "GET", "/api/openapi.json", s.obs()).json();
  REQUIRE(doc.is_object());
  CHECK(doc["openapi"].get<std::string>().rfind("3.", 0) == 0);
  std::set<std::pair<std::string, std::string>> documented, served;
  for (const auto& [path, item] : doc["paths"].items())
    for (const auto& [method, _] : item.items()) {
      std::string m = method;
      std::transform(m.begin(), m.end(), m.begin(), ::toupper);
      documented.insert({m, path});
    }
  for (const auto& route : s.server->routes()) served.insert(route);
  CHECK(served == documented);
}

TEST_CASE("the OpenAPI document describes each route's parameters, body and answers", "[server][openapi]") {
  TestServer s;
  const json doc = http(s.port(), "GET", "/api/openapi.json", s.obs()).json();
  const json& teach = doc["paths"]["/api/teach"]["post"];
  CHECK(teach["x-role"] == "operator");
  CHECK(teach["requestBody"]["content"]["application/json"]["schema"]["required"] == json::array({"name"}));
  CHECK(teach["responses"].contains("201"));
  CHECK(teach["responses"].contains("409"));
  const json& keyframe = doc["paths"]["/api/routes/{id}/keyframes/{k}"]["get"];
  REQUIRE(keyframe["parameters"].size() == 2);
  CHECK(keyframe["parameters"][1]["name"] == "k");
  CHECK(keyframe["parameters"][1]["schema"]["type"] == "integer");
  const json& video = doc["paths"]["/api/video.mjpg"]["get"];
  CHECK(video["parameters"][0]["in"] == "query");
  CHECK(video["responses"]["200"]["content"].contains("multipart/x-mixed-replace"));
  CHECK_FALSE(doc["paths"]["/api/stream"]["get"]["responses"]["101"].contains("content"));
}

TEST_CASE("every served route is reachable and others are not", "[server][openapi]") {
  TestServer s;
  const auto no_endpoint = [](const HttpResult& r) {
    return r.status == 405 ||
           (r.status == 404 && r.json()["error"]["message"].get<std::string>().rfind("no such endpoint", 0) == 0);
  };
  for (const auto& [method, pattern] : s.server->routes()) {
    if (pattern == "/api/video.mjpg" || pattern.rfind("/api/drone/", 0) == 0) continue;  // streams, moves
    std::string path = pattern;
    for (const auto& [from, to] :
         std::vector<std::pair<std::string, std::string>>{{"{id}", "some-route"}, {"{k}", "0"}})
      if (auto at = path.find(from); at != std::string::npos) path.replace(at, from.size(), to);
    INFO(method << " " << path);
    CHECK_FALSE(no_endpoint(http(s.port(), method, path, s.op())));
    CHECK(no_endpoint(http(s.port(), "PUT", path, s.op())));
  }
}

TEST_CASE("static files come with their MIME type", "[server][static]") {
  TestServer s;
  const auto web = s.dir.path / "web";
  std::ofstream(web / "index.html") << "<!doctype html><title>semvtr</title>";
  std::filesystem::create_directories(web / "js");
  std::ofstream(web / "js" / "app.js") << "export const x = 1;";
  std::ofstream(web / "style.css") << "body{}";
  auto r = http(s.port(), "GET", "/");
  CHECK(r.status == 200);
  CHECK(r.headers.at("content-type") == "text/html; charset=utf-8");
  CHECK(http(s.port(), "GET", "/js/app.js").headers.at("content-type") == "text/javascript; charset=utf-8");
  CHECK(http(s.port(), "GET", "/style.css").headers.at("content-type") == "text/css; charset=utf-8");
  CHECK(http(s.port(), "GET", "/missing.js").status == 404);
}

TEST_CASE("static files never leave the web folder", "[server][static]") {
  TestServer s;
  const auto web = s.dir.path / "web";
  std::ofstream(s.dir.path / "secret.txt") << "TOP-SECRET-CONTENT";
  std::filesystem::create_symlink(s.dir.path / "secret.txt", web / "link.txt");
  for (const std::string target : {"/../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E%2Fsecret.txt", "/..%5csecret.txt",
                                   "/link.txt", "/./../secret.txt", "/%00", "/js/%"}) {
    const std::string answer =
        raw_exchange(s.port(), "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    INFO(target);
    CHECK(answer.find("TOP-SECRET-CONTENT") == std::string::npos);
    CHECK((answer.rfind("HTTP/1.1 404", 0) == 0 || answer.rfind("HTTP/1.1 400", 0) == 0));
  }
  CHECK(http(s.port(), "GET", "/api/status", s.obs()).status == 200);
}

TEST_CASE("authenticated connections over the limit get 503", "[server][limits]") {
  TestServer s(nullptr, [](server::ServerConfig& c) { c.max_connections = 2; });
  WsClient a(s.port(), {{"Authorization", s.obs()}}), b(s.port(), {{"Authorization", s.obs()}});
  REQUIRE(a.connected());
  REQUIRE(b.connected());
  const std::string answer =
      raw_exchange(s.port(), "GET /api/status HTTP/1.1\r\nHost: x\r\nAuthorization: " + s.obs() + "\r\n\r\n");
  CHECK(answer.rfind("HTTP/1.1 503", 0) == 0);
  CHECK(answer.find("too many connections") != std::string::npos);
}

TEST_CASE("a request that never completes is cut off at the request timeout", "[server][limits]") {
  TestServer s(nullptr, [](server::ServerConfig& c) { c.request_timeout = std::chrono::milliseconds(500); });
  const auto start = std::chrono::steady_clock::now();
  const std::string answer =
      raw_exchange(s.port(), "GET /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow:", std::chrono::milliseconds(5000));
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(answer.empty());
  CHECK(elapsed == Approx(0.5).margin(0.4));
  CHECK(http(s.port(), "GET", "/api/status", s.obs()).status == 200);
}

TEST_CASE("the tokens survive a restart", "[server][auth]") {
  TempDir dir;
  std::string first;
  {
    server::Server a(test_config(dir.path), std::make_shared<FakeVehicle>());
    first = a.operator_token();
  }
  server::Server b(test_config(dir.path), std::make_shared<FakeVehicle>());
  CHECK(b.operator_token() == first);
  CHECK(b.operator_token() != b.observer_token());
}
