// End to end over the Bebop's native protocol: the server drives a BebopLink connected to a
// FakeBebop on 127.0.0.1, as `semvtr serve --drone bebop` does with a real drone.

#include <catch2/catch.hpp>

#include <cmath>

#include "semvtr/drone/bebop/bebop_link.hpp"
#include "semvtr/drone/bebop/fake_bebop.hpp"
#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using namespace std::chrono_literals;

namespace {

nlohmann::json drone_status(const TestServer& s) {
  return http(s.port(), "GET", "/api/status", s.obs()).json()["drone"];
}

}  // namespace

TEST_CASE("the server takes off, flies, streams and lands the fake Bebop", "[server][bebop]") {
  bebop::FakeBebopOptions o;
  o.use_free_ports();
  o.seed = 3;
  bebop::FakeBebop fake(o);
  fake.start();
  bebop::BebopConfig c;
  c.address = "127.0.0.1";
  c.discovery_port = fake.port();
  c.d2c_port = 0;
  c.video_port = 0;
  auto link = std::make_shared<bebop::BebopLink>(c);
  link->connect();
  REQUIRE(link->wait_ready(10s));
  TestServer s(link);

  const auto takeoff = http(s.port(), "POST", "/api/drone/takeoff", s.op());
  CHECK(takeoff.status / 100 == 2);
  REQUIRE(eventually([&] { return drone_status(s)["flying_state"] == "hovering"; }, 15s));
  const auto status = drone_status(s);
  CHECK(status["link_ok"] == true);
  CHECK(status["altitude_m"].get<double>() == Approx(1.0).margin(0.2));  // the fake's take-off height
  CHECK(status["battery_percent"].get<double>() > 0);

  // Fly forward by sticks (PCMD): the fake's vehicle moves along its heading.
  const Pose before = fake.pose();
  WsClient pilot(s.port(), {{"Authorization", s.op()}});
  REQUIRE(pilot.connected());
  const auto moved = [&] { return std::hypot(fake.pose().x - before.x, fake.pose().y - before.y) > 0.2; };
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (!moved() && std::chrono::steady_clock::now() < until) {
    pilot.send(R"({"type": "stick", "forward": 0.3})");
    std::this_thread::sleep_for(100ms);
  }
  CHECK(moved());

  // The camera arrives as H.264, decoded, and is served as MJPEG.
  const std::string video = raw_exchange(
      s.port(), "GET /api/video.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: " + s.obs() + "\r\n\r\n", 3000ms);
  CHECK(video.find("image/jpeg") != std::string::npos);
  CHECK(link->frames_decoded() > 0);

  const auto land = http(s.port(), "POST", "/api/drone/land", s.op());
  CHECK(land.status / 100 == 2);
  CHECK(eventually([&] { return fake.flying_state() == FlyingState::landed; }, 15s));
  CHECK(eventually([&] { return drone_status(s)["flying_state"] == "landed"; }, 5s));
}
