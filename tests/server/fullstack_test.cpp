// The whole stack as a user runs it, every real part but the airframe: `semvtr fake-bebop`
// (ARSDK3 over UDP, the picture render as RTP/H.264) and `semvtr serve --drone bebop --model ssd`
// (H.264 decoding, the CNN, the matcher, the controller, PCMD), two processes on 127.0.0.1. The
// test is the operator: it takes off, teaches by stick messages over the WebSocket, flies back
// towards the start by sticks, repeats, and the drone must finish at the end of the route.
//
// The sticks come from the world's teach path (TeachAutopilot) and the fake's true pose, which
// it prints (--print-pose); the server never sees that pose. And `serve --drone sim --model ssd`
// as a process: the network, not the world's model, detects.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>

#include <catch2/catch.hpp>

#include "child_process.hpp"
#include "semvtr/drone/teach_path.hpp"
#include "semvtr/drone/world.hpp"
#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using nlohmann::json;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

constexpr auto kStickPeriod = 50ms;  // the console sends sticks at 10-20 Hz

// The world flown; SEMVTR_FULLSTACK_WORLD names another (sfu-arena checks the plumbing).
fs::path world_file() {
  const char* other = std::getenv("SEMVTR_FULLSTACK_WORLD");
  return other ? fs::path(other) : fs::path(SEMVTR_SHARED_DIR) / "worlds" / "photo-arena.json";
}

// The fake Bebop, printing its true pose every 100 ms.
struct FakeBebopProcess {
  explicit FakeBebopProcess(const fs::path& world)
      : process({SEMVTR_BINARY, "fake-bebop", "--world", world.string(), "--port", "0", "--c2d-port", "0",
                 "--video-port", "0", "--print-pose", "100"}) {}

  int port(std::chrono::milliseconds timeout) {
    const auto m = process.wait_for(std::regex(R"(on 127\.0\.0\.1:(\d+))"), timeout);
    return m ? std::stoi((*m)[1]) : 0;
  }
  std::optional<Pose> pose() const {
    static const std::regex line(R"(pose x=(\S+) y=(\S+) z=(\S+) yaw=(\S+) state=)");
    const auto m = process.last_match(line);
    if (!m) return std::nullopt;
    return Pose{std::stod((*m)[1]), std::stod((*m)[2]), std::stod((*m)[3]), std::stod((*m)[4])};
  }
  ChildProcess process;
};

// `semvtr serve --drone bebop --model ssd --tile 300 --tiles 2` (the far-field tiles: the SSD
// reads photo-arena's last leg only with them, docs/experiments.md) connected to the fake on
// `fake_port`; every port its own free one. Runs in the source tree, where models/ is.
ChildProcess serve_bebop(const fs::path& dir, int fake_port) {
  const fs::path config = dir / "bebop.json";
  std::ofstream(config)
      << json{{"address", "127.0.0.1"}, {"discovery_port", fake_port}, {"d2c_port", 0}, {"video_port", 0}}.dump();
  return ChildProcess({SEMVTR_BINARY, "serve", "--drone", "bebop", "--bebop-config", config.string(), "--model", "ssd",
                       "--tile", "300", "--tiles", "2", "--port", "0", "--data", (dir / "data").string()},
                      SEMVTR_SOURCE_DIR);
}

// Whether models/ has the SSD (with a WARN when not: `bash scripts/setup-models.sh` derives it).
bool have_ssd() {
  if (fs::exists(fs::path(SEMVTR_SOURCE_DIR) / "models" / "ssd_mobilenet_v2_coco.onnx")) return true;
  WARN("skipped: models/ssd_mobilenet_v2_coco.onnx is absent; run `bash scripts/setup-models.sh`");
  return false;
}

void send_stick(WsClient& pilot, const VelocityCommand& c) {
  pilot.send(json{{"type", "stick"},
                  {"forward", c.forward},
                  {"lateral", c.lateral},
                  {"vertical", c.vertical},
                  {"yaw_rate", c.yaw_rate}}
                 .dump());
}

double wrap(double angle) { return std::remainder(angle, 2 * std::numbers::pi); }
double distance(const Pose& a, double x, double y) { return std::hypot(a.x - x, a.y - y); }

// Sticks towards `goal` (position, altitude and heading), proportional, in body axes.
VelocityCommand towards(const Pose& now, const Pose& goal) {
  const double dx = goal.x - now.x, dy = goal.y - now.y;
  const double c = std::cos(now.yaw), s = std::sin(now.yaw);
  const auto clamp = [](double v, double limit) { return std::clamp(v, -limit, limit); };
  return {clamp(0.5 * (c * dx + s * dy), 0.3), clamp(0.5 * (-s * dx + c * dy), 0.3), clamp(goal.z - now.z, 0.5),
          clamp(1.0 * wrap(goal.yaw - now.yaw), 0.5)};
}

std::string describe(const std::optional<Pose>& p) {
  if (!p) return "(no pose yet)";
  return "(" + std::to_string(p->x) + ", " + std::to_string(p->y) + ", " + std::to_string(p->z) + ") yaw " +
         std::to_string(p->yaw);
}

// Flies `pilot`'s path by stick messages from the fake's true pose, at most `limit_s`; returns it
// (finished() when it reached the end).
TeachAutopilot fly_by_sticks(WsClient& pilot, const FakeBebopProcess& fake, TeachAutopilot autopilot, double limit_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(limit_s * 1000));
  while (!autopilot.finished() && std::chrono::steady_clock::now() < deadline) {
    if (const auto pose = fake.pose()) send_stick(pilot, autopilot.command(*pose));
    std::this_thread::sleep_for(kStickPeriod);
  }
  send_stick(pilot, VelocityCommand::hover());
  return autopilot;
}

std::string mission_summary(const json& status) {
  const json& m = status["mission"];
  return "mission state '" + m["state"].get<std::string>() + "', reason '" + m["reason"].get<std::string>() +
         "', keyframe " + m["keyframe"].dump() + ", progress " + status["mission"]["progress"].dump() + ", detector " +
         status["detector"].dump();
}

}  // namespace

TEST_CASE("taught by sticks against fake-bebop, the real detector repeats the route to its end",
          "[fullstack][bebop][detector]") {
  if (!have_ssd()) return;
  const World world = load_world(world_file().string());
  const TeachAutopilot teach(world);
  const Pose start = teach.start_pose(), end = teach.path().pose_at(teach.path().length_m());
  TempDir dir;

  FakeBebopProcess fake(world_file());
  const int fake_port = fake.port(10s);
  INFO(fake.process.output());
  REQUIRE(fake_port > 0);
  ChildProcess serve = serve_bebop(dir.path, fake_port);
  const auto server = wait_for_serve(serve, 60s);
  INFO(serve.output());
  REQUIRE(server);
  const auto [port, op] = *server;
  WsClient pilot(port, {{"Authorization", op}});
  REQUIRE(pilot.connected());

  REQUIRE(http(port, "POST", "/api/drone/takeoff", op).status / 100 == 2);
  REQUIRE(wait_status(
              port, op, [](const json& s) { return s["drone"]["flying_state"] == "hovering"; },
              20s)["drone"]["flying_state"] == "hovering");

  // Teach: the pilot flies the world's teach path by sticks, then stops the teach.
  const auto taught = http(port, "POST", "/api/teach", op, R"({"name": "Full stack", "pilot": "manual"})");
  REQUIRE(taught.status == 201);
  const TeachAutopilot taught_by = fly_by_sticks(pilot, fake, teach, 3 * teach.duration_s() + 30);
  INFO("taught " << taught_by.progress_m() << " of " << teach.path().length_m() << " m, now at "
                 << describe(fake.pose()));
  REQUIRE(taught_by.finished());
  const auto stopped = http(port, "POST", "/api/teach/stop", op);
  REQUIRE(stopped.status == 200);
  const std::string route_id = stopped.json()["route"]["id"];
  const json route = http(port, "GET", "/api/routes/" + route_id, op).json();
  const std::size_t keyframes = route["keyframes"].size();
  std::size_t seeing = 0;
  for (const auto& k : route["keyframes"]) seeing += !k["objects"].empty();
  INFO(keyframes << " keyframes, " << seeing << " with objects from the CNN");
  REQUIRE(keyframes >= 10);
  REQUIRE(seeing * 4 >= keyframes * 3);  // most keyframes: the pictures are readable after H.264

  // Back to the start by sticks along the path reversed (the straight line may cross objects),
  // then turn to face along the route.
  World back_world = world;
  std::reverse(back_world.teach.path.begin(), back_world.teach.path.end());
  fly_by_sticks(pilot, fake, TeachAutopilot(back_world), 3 * teach.duration_s() + 30);
  const auto facing_start = [&] {
    const auto p = fake.pose();
    return p && distance(*p, start.x, start.y) < 0.3 && std::abs(wrap(p->yaw - start.yaw)) < 0.15;
  };
  const auto turn_deadline = std::chrono::steady_clock::now() + 30s;
  while (!facing_start() && std::chrono::steady_clock::now() < turn_deadline) {
    send_stick(pilot, towards(*fake.pose(), {start.x, start.y, world.teach.altitude_m, start.yaw}));
    std::this_thread::sleep_for(kStickPeriod);
  }
  send_stick(pilot, VelocityCommand::hover());
  INFO("back at " << describe(fake.pose()) << ", the route starts at " << describe(start));
  REQUIRE(facing_start());

  // Repeat to the end; the time allowed is the world's limit on a repeat, plus relocalizing.
  REQUIRE(http(port, "POST", "/api/repeat", op, json{{"route", route_id}}.dump()).status / 100 == 2);
  const auto allowed = std::chrono::seconds(static_cast<int>(world.repeat.time_limit_factor * teach.duration_s() + 60));
  const json last = wait_status(
      port, op, [](const json& s) { return s["mission"]["state"] == "finished" || s["mission"]["state"] == "aborted"; },
      allowed);
  INFO(mission_summary(last));
  INFO("semvtr serve said:\n" << serve.output());
  REQUIRE(last["mission"]["state"] == "finished");
  const Pose at = *fake.pose();
  INFO("ended at " << describe(at) << ", the route ends at " << describe(end));
  CHECK(distance(at, end.x, end.y) <= world.repeat.success_radius_m);

  CHECK(http(port, "POST", "/api/drone/land", op).status == 200);
  CHECK(serve.interrupt() == 0);
  CHECK(fake.process.interrupt() == 0);
}

TEST_CASE("serve --drone sim --model ssd: the network reads the rendered camera, not the world's model",
          "[fullstack][sim][detector]") {
  if (!have_ssd()) return;
  TempDir dir;
  ChildProcess serve({SEMVTR_BINARY, "serve", "--drone", "sim", "--world", world_file().string(), "--model", "ssd",
                      "--port", "0", "--data", (dir.path / "data").string()},
                     SEMVTR_SOURCE_DIR);
  const auto server = wait_for_serve(serve, 60s);
  INFO(serve.output());
  REQUIRE(server);
  const json st = wait_status(
      server->port, server->token,
      [](const json& s) { return s["detector"].is_object() && s["detector"]["detected"].get<int>() >= 10; }, 30s);
  INFO(st.dump());
  CHECK(st["drone"]["simulator"] == true);
  REQUIRE(st["detector"].is_object());  // null would mean the world's modelled detections
  CHECK(st["detector"]["detected"].get<int>() >= 10);
  CHECK(st["detector"]["rate_hz"].get<double>() > 0);
  CHECK(st["detector"]["latency_ms"].get<double>() > 0);
  CHECK(st["detector"]["failed"] == 0);
  CHECK(serve.interrupt() == 0);
}
