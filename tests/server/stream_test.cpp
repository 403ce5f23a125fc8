// The WebSocket stream and MJPEG over real sockets: what clients receive, piloting with the
// deadman, refusals, a stalled client costing the control loop nothing, graceful shutdown.

#include <catch2/catch.hpp>

#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

std::shared_ptr<FakeVehicle> hovering_vehicle() {
  auto v = std::make_shared<FakeVehicle>();
  v->set_flying_state(FlyingState::hovering);
  return v;
}

std::string origin(const TestServer& s) { return "http://127.0.0.1:" + std::to_string(s.port()); }

}  // namespace

TEST_CASE("a stream client first gets hello with its role, then state", "[server][stream]") {
  TestServer s;
  WsClient c(s.port(), {{"Authorization", s.obs()}});
  REQUIRE(c.connected());
  const auto hello = c.read(2s);
  REQUIRE(hello);
  CHECK((*hello)["type"] == "hello");
  CHECK((*hello)["role"] == "observer");
  CHECK((*hello)["deadman_ms"] == 500);
  const auto state = c.read_type("state", 2s);
  REQUIRE(state);
  CHECK((*state)["mission"]["state"] == "idle");
  CHECK((*state)["t"].is_number());
}

TEST_CASE("two observers and an operator all receive the streams", "[server][stream]") {
  TestServer s;
  WsClient a(s.port(), {{"Authorization", s.obs()}}), b(s.port(), {{"Authorization", s.obs()}}),
      o(s.port(), {{"Authorization", s.op()}});
  for (WsClient* c : {&a, &b, &o}) {
    REQUIRE(c->connected());
    const auto d = c->read_type("detections", 3s);
    REQUIRE(d);
    REQUIRE((*d)["objects"].size() == 2);
    CHECK((*d)["objects"][0]["class_name"] == "chair");
    CHECK((*d)["objects"][0]["kept"] == true);
    CHECK(c->read_type("telemetry", 2s));
    CHECK(c->read_type("pose", 2s));
    CHECK(c->read_type("control", 2s));
  }
}

namespace {

// The status line of the answer to a WebSocket upgrade with these extra header lines.
std::string upgrade_answer(const TestServer& s, const std::string& headers) {
  const std::string answer =
      raw_exchange(s.port(),
                   "GET /api/stream HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(s.port()) +
                       "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
                       "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n" +
                       headers + "\r\n",
                   std::chrono::milliseconds(1000));
  return answer.substr(0, answer.find("\r\n"));
}

}  // namespace

TEST_CASE("stream upgrades need a token", "[server][stream][auth]") {
  TestServer s;
  CHECK(upgrade_answer(s, "") == "HTTP/1.1 401 Unauthorized");
  WsClient c(s.port(), {});
  CHECK_FALSE(c.connected());
}

TEST_CASE("stream upgrades from another origin are refused", "[server][stream][auth]") {
  TestServer s;
  CHECK(upgrade_answer(s, "Authorization: " + s.op() + "\r\nOrigin: http://evil.example\r\n") ==
        "HTTP/1.1 403 Forbidden");
  WsClient evil(s.port(), {{"Authorization", s.op()}, {"Origin", "http://evil.example"}});
  CHECK_FALSE(evil.connected());
  WsClient own(s.port(), {{"Cookie", "semvtr_token=" + s.server->operator_token()}, {"Origin", origin(s)}});
  CHECK(own.connected());
}

TEST_CASE("a stream upgrade with an Origin that is not UTF-8 is refused", "[server][stream][auth][utf8]") {
  TestServer s;
  CHECK(upgrade_answer(s, "Authorization: " + s.op() + "\r\nOrigin: \xff\r\n") == "HTTP/1.1 403 Forbidden");
  WsClient own(s.port(), {{"Authorization", s.op()}});
  CHECK(own.connected());
}

TEST_CASE("an observer cannot pilot", "[server][stream][auth]") {
  auto v = hovering_vehicle();
  TestServer s(v);
  WsClient c(s.port(), {{"Authorization", s.obs()}});
  REQUIRE(c.connected());
  c.send(R"({"type": "stick", "forward": 0.5})");
  const auto e = c.read_type("error", 2s);
  REQUIRE(e);
  CHECK((*e)["code"] == "forbidden");
  c.send(R"({"type": "emergency"})");
  CHECK(c.read_type("error", 2s));
  CHECK(v->emergencies() == 0);
}

TEST_CASE("operator sticks fly the drone until the deadman hovers it", "[server][stream][pilot]") {
  auto v = hovering_vehicle();
  TestServer s(v);
  WsClient c(s.port(), {{"Authorization", s.op()}});
  REQUIRE(c.connected());
  c.send(R"({"type": "stick", "forward": 0.5, "yaw_rate": -0.25})");
  CHECK(eventually([&] { return v->last_command().forward == 0.5; }, 1s));
  CHECK(v->last_command().yaw_rate == -0.25);
  // No more sticks: hover within the 500 ms deadman (plus a frame or two).
  std::this_thread::sleep_for(650ms);
  CHECK(v->last_command() == VelocityCommand::hover());
}

TEST_CASE("bad stick messages get an error and the socket stays open", "[server][stream][input]") {
  auto v = hovering_vehicle();
  TestServer s(v);
  WsClient c(s.port(), {{"Authorization", s.op()}});
  REQUIRE(c.connected());
  for (const std::string bad : {R"({"type": "stick", "forward": 3})", R"({"type": "stick", "forward": "fast"})",
                                R"({"type": "stick", "speed": 1})", R"({"type": "warp"})", "not json", "[1]"}) {
    INFO(bad);
    c.send(bad);
    const auto e = c.read_type("error", 2s);
    REQUIRE(e);
    CHECK((*e)["code"] == "bad_request");
  }
  c.send(R"({"type": "ping", "id": 7})");
  const auto pong = c.read_type("pong", 2s);
  REQUIRE(pong);
  CHECK((*pong)["id"] == 7);
}

TEST_CASE("emergency over the stream cuts the motors", "[server][stream][pilot]") {
  auto v = hovering_vehicle();
  TestServer s(v);
  WsClient c(s.port(), {{"Authorization", s.op()}});
  REQUIRE(c.connected());
  c.send(R"({"type": "emergency"})");
  CHECK(eventually([&] { return v->emergencies() == 1; }, 2s));
  CHECK(v->telemetry().flying_state == FlyingState::emergency);
}

TEST_CASE("a stalled client does not slow the control loop and is closed", "[server][stream][stall]") {
  auto v = hovering_vehicle();
  TestServer s(v, [](server::ServerConfig& c) {
    c.stall_timeout = 1500ms;
    c.stream_send_buffer_bytes = 4096;
    c.pipeline.telemetry_hz = c.pipeline.pose_hz = c.pipeline.control_hz = 30;
  });
  WsClient reader(s.port(), {{"Authorization", s.obs()}});
  REQUIRE(reader.connected());
  // A stalled video client too: MJPEG frames fill its buffers at once.
  std::thread video([&] {
    raw_exchange(s.port(), "GET /api/video.mjpg HTTP/1.1\r\nHost: x\r\nAuthorization: " + s.obs() + "\r\n\r\n", 100ms);
  });
  WsClient stalled(s.port(), {{"Authorization", s.obs()}}, false);
  REQUIRE(stalled.connected());
  const auto before = s.server->pipeline().tick_stats().ticks;
  std::size_t max_queued = 0;
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < until) {
    max_queued = std::max(max_queued, s.server->hub().queued_bytes());
    std::this_thread::sleep_for(20ms);
  }
  video.join();
  const auto stats = s.server->pipeline().tick_stats();
  const std::size_t n = stats.ticks - before;
  REQUIRE(n > 60);
  const std::vector<double> periods(stats.periods_ms.end() - std::ptrdiff_t(n - 1), stats.periods_ms.end());
  // The fake camera runs at 30 Hz: 33.3 ms per frame.
  CHECK(percentile(periods, 0.5) == Approx(33.3).margin(3));
  // No tick lost while the client stalls: about 90 in 3 s. (The jitter tail depends on the
  // machine's load, not on the clients: bench/server_bench measures it.)
  CHECK(n >= 80);
  CHECK(max_queued < 256 * 1024);  // a few latest-wins slots and the log queue, not a backlog
  // The stalled client was closed; the reader still receives.
  CHECK(eventually([&] { return s.server->hub().subscriber_count() == 1; }, 4s));
  CHECK(reader.read_type("telemetry", 1s));
}

TEST_CASE("MJPEG sends JPEG parts with the multipart boundary", "[server][video]") {
  TestServer s;
  const std::string answer = raw_exchange(
      s.port(), "GET /api/video.mjpg?fps=5 HTTP/1.1\r\nHost: x\r\nAuthorization: " + s.obs() + "\r\n\r\n", 1500ms);
  REQUIRE(answer.rfind("HTTP/1.1 200", 0) == 0);
  CHECK(answer.find("multipart/x-mixed-replace; boundary=semvtrframe") != std::string::npos);
  const auto part = answer.find("--semvtrframe\r\nContent-Type: image/jpeg\r\n");
  REQUIRE(part != std::string::npos);
  const auto jpeg = answer.find("\r\n\r\n", part) + 4;
  CHECK(static_cast<unsigned char>(answer[jpeg]) == 0xFF);
  CHECK(static_cast<unsigned char>(answer[jpeg + 1]) == 0xD8);
}

TEST_CASE("MJPEG needs a token", "[server][video][auth]") {
  TestServer s;
  const std::string answer =
      raw_exchange(s.port(), "GET /api/video.mjpg HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  CHECK(answer.rfind("HTTP/1.1 401", 0) == 0);
}

TEST_CASE("shutdown lands the drone and closes the clients", "[server][shutdown]") {
  auto v = hovering_vehicle();
  auto s = std::make_unique<TestServer>(v);
  WsClient c(s->port(), {{"Authorization", s->obs()}});
  REQUIRE(c.connected());
  REQUIRE(c.read_type("state", 2s));
  const auto start = std::chrono::steady_clock::now();
  s->server->stop();
  CHECK(std::chrono::steady_clock::now() - start < 3s);
  CHECK(v->telemetry().flying_state == FlyingState::landed);
  CHECK(eventually([&] { return c.closed_by_server(); }, 2s));
}

namespace {

// The next routes_changed message within 3 s, as {change, route}; empty when none came.
std::pair<std::string, std::string> next_routes_changed(WsClient& c) {
  const auto m = c.read_type("routes_changed", 3s);
  if (!m) return {};
  return {(*m)["change"].get<std::string>(), (*m)["route"].get<std::string>()};
}

}  // namespace

TEST_CASE("the stream says routes_changed when a teach creates its route and when it is saved",
          "[server][stream][routes]") {
  TestServer s;
  WsClient c(s.port(), {{"Authorization", s.obs()}});
  REQUIRE(c.connected());
  REQUIRE(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "Lab loop"})").status == 201);
  CHECK(next_routes_changed(c) == std::pair<std::string, std::string>{"created", "lab-loop"});
  REQUIRE(http(s.port(), "POST", "/api/teach/stop", s.op()).status == 200);
  CHECK(next_routes_changed(c) == std::pair<std::string, std::string>{"saved", "lab-loop"});
}

TEST_CASE("the stream says routes_changed when a route is renamed or deleted over REST", "[server][stream][routes]") {
  TestServer s;
  REQUIRE(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "Lab loop"})").status == 201);
  REQUIRE(http(s.port(), "POST", "/api/teach/stop", s.op()).status == 200);
  WsClient c(s.port(), {{"Authorization", s.obs()}});
  REQUIRE(c.connected());
  REQUIRE(http(s.port(), "PATCH", "/api/routes/lab-loop", s.op(), R"({"name": "Renamed"})").status == 200);
  CHECK(next_routes_changed(c) == std::pair<std::string, std::string>{"renamed", "lab-loop"});
  REQUIRE(http(s.port(), "DELETE", "/api/routes/lab-loop", s.op()).status == 200);
  CHECK(next_routes_changed(c) == std::pair<std::string, std::string>{"deleted", "lab-loop"});
}

TEST_CASE("a refused delete says nothing on the stream", "[server][stream][routes]") {
  TestServer s;
  WsClient c(s.port(), {{"Authorization", s.obs()}});
  REQUIRE(c.connected());
  REQUIRE(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "Lab loop"})").status == 201);
  REQUIRE(next_routes_changed(c).first == "created");
  CHECK(http(s.port(), "DELETE", "/api/routes/lab-loop", s.op()).status == 409);  // being taught
  CHECK(http(s.port(), "DELETE", "/api/routes/no-such", s.op()).status == 404);
  CHECK(next_routes_changed(c).first.empty());
}
