// A scripted mission in the simulator entirely over HTTP: teach with the autopilot, list the
// route, put the drone back at the start, repeat, and the mission finishes near the end of the
// route, while a WebSocket client watches the heatmap, detections and matches; both missions are
// recorded as flights.

#include <cmath>
#include <thread>

#include <catch2/catch.hpp>

#include "semvtr/drone/simulated_drone.hpp"
#include "semvtr/storage/flight_replay.hpp"
#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

constexpr double kTimeScale = 1.0;  // real time: faster drops frames on a loaded machine

struct SimServer {
  SimServer() {
    World world = default_world();
    SimulatedDroneOptions options;
    options.time_scale = kTimeScale;
    drone = std::make_shared<SimulatedDrone>(world, options);
    drone->start();
    server = std::make_unique<TestServer>(drone);
  }
  std::shared_ptr<SimulatedDrone> drone;
  std::unique_ptr<TestServer> server;
};

json status(const TestServer& s) { return http(s.port(), "GET", "/api/status", s.obs()).json(); }

// Polls the status until `done` or `timeout`; returns the last status.
template <class F> json wait_status(const TestServer& s, F&& done, std::chrono::seconds timeout) {
  json last;
  eventually(
      [&] {
        last = status(s);
        return done(last);
      },
      timeout);
  return last;
}

}  // namespace

TEST_CASE("a scripted teach and repeat in the simulator over HTTP finishes near the end", "[server][mission][sim]") {
  SimServer sim;
  const TestServer& s = *sim.server;
  const World& world = sim.drone->world();

  CHECK(http(s.port(), "GET", "/api/world", s.obs()).json()["teach"]["path"].size() == world.teach.path.size());

  // Teach with the autopilot; it ends by itself at the end of the path.
  auto r = http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "Arena loop", "pilot": "autopilot"})");
  REQUIRE(r.status == 201);
  const std::string id = r.json()["route"]["id"];
  CHECK(id == "arena-loop");
  CHECK(wait_status(
            s, [](const json& st) { return st["mission"]["state"] == "teaching"; }, 10s)["mission"]["pilot"] ==
        "autopilot");
  const json taught = wait_status(
      s,
      [](const json& st) {  // and the writer thread wrote the manifest
        return st["mission"]["state"] != "teaching" && st["mission"]["starting"].is_null() &&
               st["mission"]["route"]["complete"] == true;
      },
      120s);
  REQUIRE(taught["mission"]["state"] == "idle");

  const json routes = http(s.port(), "GET", "/api/routes", s.obs()).json()["routes"];
  REQUIRE(routes.size() == 1);
  CHECK(routes[0]["id"] == id);
  const int keyframes = routes[0]["keyframe_count"];
  CHECK(keyframes > 50);
  CHECK(routes[0]["metadata"]["pilot"] == "autopilot");
  CHECK(http(s.port(), "GET", "/api/routes/" + id + "/keyframes/0/thumbnail.jpg", s.obs()).headers["content-type"] ==
        "image/jpeg");
  CHECK(http(s.port(), "GET", "/api/routes/" + id, s.obs()).json()["keyframes"].size() == std::size_t(keyframes));

  // Back to the start, then repeat while a client watches.
  REQUIRE(http(s.port(), "POST", "/api/sim/reset", s.op()).status == 200);
  WsClient watcher(s.port(), {{"Authorization", s.obs()}});
  REQUIRE(watcher.connected());
  r = http(s.port(), "POST", "/api/repeat", s.op(), json{{"route", id}, {"keep_experience", true}}.dump());
  REQUIRE(r.status == 200);

  const auto heatmap = watcher.read_type("heatmap", 20s);
  REQUIRE(heatmap);
  CHECK((*heatmap)["values"].size() == std::size_t((*heatmap)["rows"].get<int>() * (*heatmap)["cols"].get<int>()));
  CHECK((*heatmap)["route_size"] == keyframes);
  const auto match = watcher.read_type("match", 5s);
  REQUIRE(match);
  CHECK((*match)["route"] == id);
  CHECK((*match)["current"].is_array());
  CHECK(watcher.read_type("detections", 5s));

  const json end = wait_status(
      s,
      [](const json& st) {
        const std::string state = st["mission"]["state"];
        return state == "finished" || state == "aborted";
      },
      240s);
  INFO(end.dump());
  REQUIRE(end["mission"]["state"] == "finished");
  const Pose pose = sim.drone->ground_truth();
  const Point2 last = world.teach.path.back();
  CHECK(std::hypot(pose.x - last.x, pose.y - last.y) < 2 * world.repeat.success_radius_m);
  CHECK(end["mission"]["progress"].get<double>() > 0.9);

  // The finished repeat was kept as an experience of the route, matched along most of it.
  json experiences;
  eventually(
      [&] {
        experiences = http(s.port(), "GET", "/api/routes/" + id + "/experiences", s.obs()).json()["experiences"];
        return experiences.size() == 1;
      },
      5s);
  REQUIRE(experiences.size() == 1);
  CHECK(experiences[0]["keyframe_count"] == keyframes);
  CHECK(experiences[0]["matched_keyframes"].get<int>() > keyframes / 2);
  // Kept already: nothing is left to keep after it (the console's button is not offered).
  CHECK(http(s.port(), "GET", "/api/status", s.obs()).json()["mission"]["experience_to_keep"] == false);
  CHECK(http(s.port(), "POST", "/api/routes/" + id + "/experiences", s.op(), "{}").status == 409);

  // Both missions were recorded: the repeat's flight ended finished, relocalized, and replays exactly.
  const json flights = http(s.port(), "GET", "/api/flights", s.obs()).json()["flights"];
  REQUIRE(flights.size() == 2);
  CHECK(flights[0]["kind"] == "teach");
  const std::string flight = flights[1]["id"];
  const json summary = http(s.port(), "GET", "/api/flights/" + flight, s.obs()).json();
  CHECK(summary["outcome"] == "finished");
  CHECK_FALSE(summary["relocalized"].empty());
  CHECK(replay_flight(s.dir.path / "data" / "flights" / (flight + ".flight")).identical());

  REQUIRE(http(s.port(), "POST", "/api/drone/land", s.op()).status == 200);
}

TEST_CASE("the autopilot needs the simulator", "[server][mission]") {
  TestServer s;
  const auto r = http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "x", "pilot": "autopilot"})");
  CHECK(r.status == 409);
}

TEST_CASE("a second mission while one runs is a conflict", "[server][mission]") {
  TestServer s;
  REQUIRE(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "first"})").status == 201);
  CHECK(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "second"})").status == 409);
  CHECK(http(s.port(), "DELETE", "/api/routes/first", s.op()).status == 409);
  const auto stopped = http(s.port(), "POST", "/api/teach/stop", s.op());
  CHECK(stopped.status == 200);
  CHECK(stopped.json()["route"]["id"] == "first");
  CHECK(http(s.port(), "POST", "/api/teach/stop", s.op()).status == 409);
}

TEST_CASE("manual teaching records keyframes and saves them on stop", "[server][mission]") {
  TestServer s;
  REQUIRE(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "Manual one", "pilot": "manual"})").status == 201);
  CHECK(wait_status(
            s, [](const json& st) { return st["mission"]["route"]["keyframe_count"].get<int>() >= 5; },
            10s)["mission"]["state"] == "teaching");
  const auto stopped = http(s.port(), "POST", "/api/teach/stop", s.op()).json();
  const int count = stopped["route"]["keyframe_count"];
  CHECK(count >= 5);
  const json route = http(s.port(), "GET", "/api/routes/manual-one", s.obs()).json();
  CHECK(route["keyframes"].size() == std::size_t(count));
  CHECK(route["keyframes"][0]["objects"][0]["class_name"] == "chair");
  CHECK(http(s.port(), "PATCH", "/api/routes/manual-one", s.op(), R"({"name": "Renamed"})").json()["name"] ==
        "Renamed");
  CHECK(http(s.port(), "DELETE", "/api/routes/manual-one", s.op()).status == 200);
  CHECK(http(s.port(), "GET", "/api/routes/manual-one", s.obs()).status == 404);
}

TEST_CASE("a low battery ends a teach and lands the drone", "[server][mission]") {
  auto vehicle = std::make_shared<FakeVehicle>();
  vehicle->set_flying_state(FlyingState::hovering);
  TestServer s(vehicle);
  REQUIRE(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "low", "pilot": "manual"})").status == 201);
  REQUIRE(wait_status(
              s, [](const json& st) { return st["mission"]["state"] == "teaching"; }, 5s)["mission"]["state"] ==
          "teaching");
  vehicle->set_alerts({"low_battery"});
  const json st = wait_status(
      s, [](const json& st) { return st["drone"]["flying_state"] == "landed"; }, 5s);
  CHECK(st["drone"]["flying_state"] == "landed");
  CHECK(st["mission"]["state"] == "idle");
  // The teach's keyframes are kept, as on a stop.
  CHECK(http(s.port(), "GET", "/api/routes/low", s.obs()).status == 200);
}

TEST_CASE("a low battery with no mission lands nothing: flown by hand it is only shown", "[server][mission]") {
  auto vehicle = std::make_shared<FakeVehicle>();
  vehicle->set_flying_state(FlyingState::hovering);
  vehicle->set_alerts({"low_battery"});
  TestServer s(vehicle);
  std::this_thread::sleep_for(200ms);
  CHECK(vehicle->telemetry().flying_state == FlyingState::hovering);
  CHECK(http(s.port(), "GET", "/api/status", s.obs()).json()["mission"]["state"] == "idle");
}
