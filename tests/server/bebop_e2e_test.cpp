// End to end over the Bebop's native protocol: the server drives a BebopLink connected to a
// FakeBebop on 127.0.0.1, as `semvtr serve --drone bebop` does with a real drone.

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <regex>

#include "child_process.hpp"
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

// The driver's settings for a fake on 127.0.0.1, our own ports free.
bebop::BebopConfig link_to(const bebop::FakeBebop& fake) {
  bebop::BebopConfig c;
  c.address = "127.0.0.1";
  c.discovery_port = fake.port();
  c.d2c_port = 0;
  c.video_port = 0;
  return c;
}

}  // namespace

TEST_CASE("the server takes off, flies, streams and lands the fake Bebop", "[server][bebop]") {
  bebop::FakeBebopOptions o;
  o.use_free_ports();
  o.seed = 3;
  bebop::FakeBebop fake(o);
  fake.start();
  auto link = std::make_shared<bebop::BebopLink>(link_to(fake));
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

TEST_CASE("the fake's battery drains during a teach to low_battery: the teach stops and the drone lands",
          "[server][bebop][failsafe]") {
  // 100 % in 120 s of flight from 23 %: 0.833 %/s; the reading is 20 % at 20.5, 3 s airborne
  // (after the 2 s take-off, so while teaching).
  bebop::FakeBebopOptions o;
  o.use_free_ports();
  o.battery_life_s = 120;
  o.battery_start_percent = 23;
  o.video = false;  // the teach needs the telemetry only
  bebop::FakeBebop fake(o);
  fake.start();
  bebop::BebopConfig c = link_to(fake);
  c.video = false;
  auto link = std::make_shared<bebop::BebopLink>(c);
  link->connect();
  REQUIRE(link->wait_ready(10s));
  TestServer s(link);
  const auto mission = [&] { return http(s.port(), "GET", "/api/status", s.obs()).json()["mission"]; };
  REQUIRE(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "drained", "pilot": "manual"})").status / 100 == 2);
  REQUIRE(eventually([&] { return mission()["state"] == "teaching"; }, 10s));
  CHECK(eventually([&] { return fake.flying_state() == FlyingState::landed && fake.stats().landings >= 1; }, 20s));
  CHECK(mission()["state"] != "teaching");
  CHECK(drone_status(s)["battery_percent"].get<double>() <= 20);
}

TEST_CASE("after a lost link the link comes back by itself and the mission stays ended", "[server][bebop][reconnect]") {
  bebop::FakeBebopOptions o;
  o.use_free_ports();
  o.video = false;
  auto fake = std::make_unique<bebop::FakeBebop>(o);
  fake->start();
  bebop::FakeBebopOptions again = o;  // the same drone, switched off and on: the same ports
  again.port = fake->port();
  again.c2d_port = fake->c2d_port();
  bebop::BebopConfig c = link_to(*fake);
  c.video = false;
  c.link_timeout_ms = 400;
  c.reconnect_after_ms = 800;
  c.reconnect_interval_ms = 200;
  auto link = std::make_shared<bebop::BebopLink>(c);
  link->connect();
  REQUIRE(link->wait_ready(10s));
  TestServer s(link);
  CHECK(drone_status(s)["link"] == "connected");
  REQUIRE(http(s.port(), "POST", "/api/drone/takeoff", s.op()).status / 100 == 2);
  REQUIRE(eventually([&] { return drone_status(s)["flying_state"] == "hovering"; }, 15s));
  const auto teach = http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "cut short", "pilot": "manual"})");
  REQUIRE(teach.status / 100 == 2);
  const auto mission = [&] { return http(s.port(), "GET", "/api/status", s.obs()).json()["mission"]; };
  REQUIRE(eventually([&] { return mission()["state"] == "teaching"; }, 10s));

  fake.reset();  // the drone is gone mid-teach: the teach ends there (its route is kept)
  REQUIRE(eventually([&] { return mission()["state"] != "teaching"; }, 5s));
  const auto ended = mission();
  CHECK(ended["state"] == "idle");  // a teach ends by saving what it has, not as aborted
  REQUIRE(eventually([&] { return drone_status(s)["link"] == "reconnecting"; }, 5s));
  CHECK(drone_status(s)["link_ok"] == false);
  CHECK(drone_status(s)["battery_percent"].is_null());  // not known until the drone says again
  CHECK(drone_status(s)["flying_state"] == "unknown");
  // Nothing starts while the link is down.
  CHECK(http(s.port(), "POST", "/api/drone/takeoff", s.op()).status == 409);

  bebop::FakeBebop back(again);
  back.start();
  REQUIRE(eventually([&] { return drone_status(s)["link"] == "connected"; }, 10s));
  CHECK(drone_status(s)["link_ok"] == true);
  CHECK(eventually([&] { return drone_status(s)["flying_state"] == "landed"; }, 5s));
  std::this_thread::sleep_for(500ms);
  CHECK(mission()["state"] == ended["state"]);  // the operator decides what happens next
  CHECK(mission()["starting"].is_null());
  CHECK(back.stats().takeoffs == 0);  // never back in the air on its own
  CHECK(link->reconnections() == 1);
}

namespace {

std::filesystem::path write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST_CASE("serve --drone bebop --config FILE takes the link's settings from the file's bebop section",
          "[server][bebop][config]") {
  bebop::FakeBebopOptions o;
  o.use_free_ports();
  o.video = false;
  bebop::FakeBebop fake(o);
  fake.start();
  TempDir dir;
  const nlohmann::json config = {{"bebop",
                                  {{"address", "127.0.0.1"},
                                   {"discovery_port", fake.port()},
                                   {"d2c_port", 0},
                                   {"video", false},
                                   {"max_tilt_deg", 13},
                                   {"max_vertical_speed_mps", 0.7},
                                   {"camera_tilt_deg", -20},
                                   {"link_timeout_ms", 1500},
                                   {"reconnect_after_ms", 4000}}},
                                 {"mission", nlohmann::json::object()}};
  const auto file = write_file(dir.path / "flight.json", config.dump());
  ChildProcess serve({SEMVTR_BINARY, "serve", "--drone", "bebop", "--config", file.string(), "--port", "0", "--data",
                      (dir.path / "data").string()},
                     SEMVTR_SOURCE_DIR);
  REQUIRE(wait_for_serve(serve, 60s));
  REQUIRE(eventually([&] { return fake.stats().camera_tilt_deg.has_value(); }, 10s));
  const bebop::FakeBebopStats st = fake.stats();
  CHECK(*st.max_tilt_deg == Approx(13));
  CHECK(*st.max_vertical_speed_mps == Approx(0.7));
  CHECK(*st.camera_tilt_deg == Approx(-20));
  CHECK(serve.interrupt() == 0);
}

TEST_CASE("serve --config names a bad key of its bebop section and does not start", "[server][bebop][config]") {
  TempDir dir;
  const auto file = write_file(dir.path / "bad.json", R"({"bebop": {"address": "127.0.0.1", "link_timeout": 900}})");
  ChildProcess serve({SEMVTR_BINARY, "serve", "--drone", "bebop", "--config", file.string(), "--port", "0", "--data",
                      (dir.path / "data").string()},
                     SEMVTR_SOURCE_DIR);
  REQUIRE(serve.wait_for(std::regex("bebop\\.link_timeout"), 10s));
  CHECK(serve.output().find("unknown key") != std::string::npos);
  CHECK(eventually([&] { return !serve.alive(); }, 10s));
  const auto sim = write_file(dir.path / "sim.json", R"({"bebop": {"max_tilt_deg": 12}})");
  ChildProcess wrong({SEMVTR_BINARY, "serve", "--drone", "sim", "--config", sim.string(), "--port", "0", "--data",
                      (dir.path / "data").string()},
                     SEMVTR_SOURCE_DIR);
  CHECK(wrong.wait_for(std::regex("is for --drone bebop"), 10s));
  CHECK(eventually([&] { return !wrong.alive(); }, 10s));
}
