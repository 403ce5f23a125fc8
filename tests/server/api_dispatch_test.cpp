// The API's route table without sockets: which requests it answers and which connections it
// hands to a streaming session (the WebSocket of /api/stream, the MJPEG of /api/video.mjpg).

#include <catch2/catch.hpp>

#include "detail/api.hpp"
#include "semvtr/drone/world.hpp"
#include "support.hpp"

namespace {

using namespace semvtr;
using namespace semvtr::test;
using server::detail::Api;
using server::detail::HttpRequest;
using server::detail::StreamHandover;

struct ApiOverIdlePipeline {
  TempDir dir;
  RouteStore store{dir.path};
  server::detail::Tokens tokens = server::detail::Tokens::load_or_create(dir.path);
  server::Hub hub;
  server::Pipeline pipeline{std::make_shared<FakeVehicle>(), store, hub, server::PipelineConfig{}};
  Api api{pipeline, store, tokens, dir.path / "web", "test"};

  HttpRequest get(std::string target, bool upgrade = false) const {
    HttpRequest r;
    r.method = "GET";
    r.target = std::move(target);
    r.host = "127.0.0.1:8080";
    r.authorization = "Bearer " + tokens.observer_token();
    r.upgrade = upgrade;
    return r;
  }
};

// An answer the session sends itself (no hand-over): its status, and whether the connection closes.
void check_answered(const server::detail::ApiAnswer& answer, int status, bool close) {
  CHECK_FALSE(answer.handover);
  CHECK(answer.status == status);
  CHECK(answer.close == close);
}

}  // namespace

TEST_CASE("a WebSocket upgrade of /api/stream is handed to the WebSocket session with the caller's role",
          "[server][api]") {
  ApiOverIdlePipeline f;
  const auto answer = f.api.handle(f.get("/api/stream?x=1", true));
  REQUIRE(answer.handover);
  CHECK(answer.handover->session == StreamHandover::Session::websocket);
  CHECK(answer.handover->role == server::detail::Role::observer);
}

TEST_CASE("an upgrade of any other path is refused with 404 and closes the connection", "[server][api]") {
  ApiOverIdlePipeline f;
  const auto answer = f.api.handle(f.get("/api/status", true));
  check_answered(answer, 404, true);
  CHECK(answer.body.find("no WebSocket at /api/status") != std::string::npos);
}

TEST_CASE("a cross-origin upgrade is refused with 403 even with a bearer token, and closes", "[server][api]") {
  ApiOverIdlePipeline f;
  HttpRequest r = f.get("/api/stream", true);
  r.origin = "http://elsewhere.example";
  check_answered(f.api.handle(r), 403, true);
}

TEST_CASE("GET /api/stream without an upgrade is a 400 that keeps the connection", "[server][api]") {
  ApiOverIdlePipeline f;
  check_answered(f.api.handle(f.get("/api/stream")), 400, false);
}

TEST_CASE("GET /api/video.mjpg is handed to the MJPEG session at the client's fps", "[server][api]") {
  ApiOverIdlePipeline f;
  const auto plain = f.api.handle(f.get("/api/video.mjpg"));
  REQUIRE(plain.handover);
  CHECK(plain.handover->session == StreamHandover::Session::mjpeg);
  CHECK(plain.handover->max_fps == 30);
  const auto slow = f.api.handle(f.get("/api/video.mjpg?fps=12.5"));
  REQUIRE(slow.handover);
  CHECK(slow.handover->max_fps == 12.5);
}

TEST_CASE("GET /api/video.mjpg with an fps out of 1..30 or without a token is answered, not handed over",
          "[server][api]") {
  ApiOverIdlePipeline f;
  for (const char* fps : {"0", "31", "fast"})
    check_answered(f.api.handle(f.get(std::string("/api/video.mjpg?fps=") + fps)), 400, false);
  HttpRequest anonymous = f.get("/api/video.mjpg");
  anonymous.authorization.clear();
  check_answered(f.api.handle(anonymous), 401, false);
}
