// Faults that must never kill a flight or lose a route: a full disk under a real `semvtr serve`
// (its flight recording stops first, the teach flies on),
// a route removed by another process, an exception inside a tick, non-finite telemetry, and
// orders arriving while the server shuts down.

#include <signal.h>
#include <sys/resource.h>

#include <cmath>
#include <limits>
#include <regex>

#include <catch2/catch.hpp>

#include "child_process.hpp"
#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using nlohmann::json;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

bool in_state(const json& st, const char* state) { return st["mission"]["state"] == state; }

// Teaching with at least `keyframes` keyframes on disk.
bool teaching_with(const json& st, int keyframes) {
  return in_state(st, "teaching") && st["mission"]["route"].is_object() &&
         st["mission"]["route"]["keyframe_count"].get<int>() >= keyframes;
}

// A real `semvtr serve --drone sim` whose files cannot grow beyond `max_file_bytes`
// (RLIMIT_FSIZE with SIGXFSZ ignored: write() fails with EFBIG, "File too large").
ChildProcess serve_with_file_limit(const fs::path& data, const fs::path& web, rlim_t max_file_bytes) {
  return ChildProcess(
      {SEMVTR_BINARY, "serve", "--drone", "sim", "--port", "0", "--data", data.string(), "--web", web.string()}, "",
      [max_file_bytes] {
        const rlimit limit{max_file_bytes, max_file_bytes};
        setrlimit(RLIMIT_FSIZE, &limit);
        signal(SIGXFSZ, SIG_IGN);
      });
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The number in "...; 143 keyframes kept".
int kept_in(const std::string& reason) {
  std::smatch m;
  return std::regex_search(reason, m, std::regex(R"(; (\d+) keyframes kept)")) ? std::stoi(m[1]) : -1;
}

// Lands instantly in FakeVehicle; this one stays `landing` until the test says it is down.
class SlowLandingVehicle : public FakeVehicle {
 public:
  void land() override {
    set_flying_state(FlyingState::landing);
    ++lands_;
  }
  int lands() const { return lands_; }

 private:
  std::atomic<int> lands_{0};
};

// Its own altitude and heading, and the tracked pose, are NaN.
class NanTelemetryVehicle : public FakeVehicle {
 public:
  std::optional<Frame> next_frame(std::chrono::milliseconds timeout) override {
    auto frame = FakeVehicle::next_frame(timeout);
    if (!frame) return frame;
    frame->telemetry.altitude_m = std::numeric_limits<double>::quiet_NaN();
    frame->telemetry.yaw_rad = std::numeric_limits<double>::quiet_NaN();
    frame->T_world_body->x = std::numeric_limits<double>::quiet_NaN();
    return frame;
  }
};

}  // namespace

// Big enough for the manifest and the tokens, full after a few dozen keyframe records.
constexpr rlim_t kFullDiskBytes = 8 * 1024;

TEST_CASE("a full disk aborts an autopilot teach, keeps what was written, and the drone can still land",
          "[server][fault][sim]") {
  TempDir dir;
  fs::create_directories(dir.path / "web");
  ChildProcess serve = serve_with_file_limit(dir.path / "data", dir.path / "web", kFullDiskBytes);
  const auto address = wait_for_serve(serve, 20s);
  INFO(serve.output());
  REQUIRE(address);
  REQUIRE(http(address->port, "POST", "/api/teach", address->token, R"({"name": "Full disk", "pilot": "autopilot"})")
              .status == 201);

  const json st = wait_status(
      address->port, address->token, [](const json& s) { return !in_state(s, "idle") && !in_state(s, "teaching"); },
      120s);
  INFO(st.dump());
  REQUIRE(in_state(st, "aborted"));
  const std::string reason = st["mission"]["reason"];
  CHECK(reason.find("teach aborted: cannot write keyframe ") == 0);
  CHECK(reason.find("File too large") != std::string::npos);
  const int kept = kept_in(reason);
  CHECK(kept > 0);
  CHECK(serve.alive());
  // The teach's flight recording hit the limit first: it stopped, told once, and the teach flew on.
  CHECK(occurrences(serve.output(), "flight recording stopped (the mission goes on)") == 1);
  CHECK(occurrences(serve.output(),
                    "recording stopped (the mission goes on): " + (dir.path / "data" / "flights").string()) == 1);

  CHECK(http(address->port, "POST", "/api/drone/land", address->token).status == 200);
  CHECK(wait_status(
            address->port, address->token, [](const json& s) { return s["drone"]["flying_state"] == "landed"; },
            30s)["drone"]["flying_state"] == "landed");
  const json route = http(address->port, "GET", "/api/routes/full-disk", address->token).json();
  CHECK(route["keyframes"].size() == std::size_t(kept));
  CHECK(serve.interrupt() == 0);
}

TEST_CASE("a route removed by another process while taught aborts the teach, and the drone can still land",
          "[server][fault]") {
  TestServer s;
  REQUIRE(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "Doomed"})").status == 201);
  REQUIRE(teaching_with(wait_status(
                            s.port(), s.obs(), [](const json& st) { return teaching_with(st, 2); }, 10s),
                        2));
  fs::remove_all(s.dir.path / "data" / "routes" / "doomed");

  const json st = wait_status(
      s.port(), s.obs(), [](const json& x) { return !in_state(x, "teaching"); }, 10s);
  REQUIRE(in_state(st, "aborted"));
  CHECK(st["mission"]["reason"].get<std::string>().find("the route folder was removed while being taught") !=
        std::string::npos);
  CHECK(http(s.port(), "POST", "/api/drone/land", s.op()).status == 200);
  CHECK(wait_status(
            s.port(), s.obs(), [](const json& x) { return x["drone"]["flying_state"] == "landed"; },
            5s)["drone"]["flying_state"] == "landed");
}

TEST_CASE("an exception in a tick aborts the teach, hovers, and the control loop carries on", "[server][fault]") {
  auto vehicle = std::make_shared<FakeVehicle>(30, true, false);  // detections from the detector
  auto failing = std::make_shared<std::atomic<bool>>(false);
  server::FrameDetector detector{[failing](const Frame&) -> std::optional<std::vector<Detection>> {
                                   if (*failing) throw std::runtime_error("detector exploded");
                                   return std::vector<Detection>{{56, "chair", {40, 100, 90, 200}, 0.9f}};
                                 },
                                 {}};
  TestServer s(vehicle, {}, detector);
  REQUIRE(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "First"})").status == 201);
  REQUIRE(teaching_with(wait_status(
                            s.port(), s.obs(), [](const json& st) { return teaching_with(st, 3); }, 10s),
                        3));

  *failing = true;
  const json st = wait_status(
      s.port(), s.obs(), [](const json& x) { return !in_state(x, "teaching"); }, 10s);
  REQUIRE(in_state(st, "aborted"));
  const std::string reason = st["mission"]["reason"];
  CHECK(reason.find("teach aborted: control loop fault: detector exploded") == 0);
  CHECK(kept_in(reason) >= 3);
  CHECK(st["drone"]["flying_state"] == "hovering");
  const auto commands = vehicle->commands();
  CHECK(eventually([&] { return vehicle->commands() > commands + 3; }, 5s));  // hover, tick after tick
  CHECK(vehicle->last_command() == VelocityCommand::hover());

  *failing = false;
  REQUIRE(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "Second"})").status == 201);
  CHECK(teaching_with(wait_status(
                          s.port(), s.obs(), [](const json& x) { return teaching_with(x, 3); }, 10s),
                      3));
  CHECK(http(s.port(), "GET", "/api/routes/first", s.obs()).json()["keyframes"].size() == std::size_t(kept_in(reason)));
}

TEST_CASE("non-finite telemetry from the drone does not end a teach", "[server][fault]") {
  TestServer s(std::make_shared<NanTelemetryVehicle>());
  REQUIRE(http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "Foggy"})").status == 201);
  CHECK(teaching_with(wait_status(
                          s.port(), s.obs(), [](const json& st) { return teaching_with(st, 5); }, 10s),
                      5));
  const auto stopped = http(s.port(), "POST", "/api/teach/stop", s.op());
  REQUIRE(stopped.status == 200);
  const int count = stopped.json()["route"]["keyframe_count"];
  CHECK(count >= 5);
  const json route = http(s.port(), "GET", "/api/routes/foggy", s.obs()).json();
  REQUIRE(route["keyframes"].size() == std::size_t(count));
  CHECK(route["keyframes"][0]["pose"].is_null());  // unknown, not NaN
}

TEST_CASE("while the server shuts down it refuses new orders with 503 and still lands", "[server][fault]") {
  auto vehicle = std::make_shared<SlowLandingVehicle>();
  TestServer s(vehicle);
  REQUIRE(http(s.port(), "POST", "/api/drone/takeoff", s.op()).status == 200);
  REQUIRE(wait_status(
              s.port(), s.obs(), [](const json& st) { return st["drone"]["flying_state"] == "hovering"; },
              5s)["drone"]["flying_state"] == "hovering");

  std::thread stopping([&] { s.server->stop(); });
  REQUIRE(eventually([&] { return vehicle->lands() == 1; }, 2s));
  const auto teach = http(s.port(), "POST", "/api/teach", s.op(), R"({"name": "Late"})");
  CHECK(teach.status == 503);
  CHECK(teach.json()["error"]["message"] == "the server is shutting down");
  CHECK(http(s.port(), "POST", "/api/drone/takeoff", s.op()).status == 503);
  CHECK(http(s.port(), "POST", "/api/stop", s.op()).status == 200);
  CHECK(http(s.port(), "POST", "/api/drone/land", s.op()).status == 200);
  vehicle->set_flying_state(FlyingState::landed);
  stopping.join();
  CHECK(fs::is_empty(s.dir.path / "data" / "routes"));
}

TEST_CASE("out of file descriptors the server backs off its accepts and serves again when they return",
          "[server][fault]") {
  TempDir dir;
  fs::create_directories(dir.path / "web");
  ChildProcess serve({SEMVTR_BINARY, "serve", "--drone", "sim", "--port", "0", "--data", (dir.path / "data").string(),
                      "--web", (dir.path / "web").string()});
  const auto at = wait_for_serve(serve, 20s);
  REQUIRE(at);
  REQUIRE(http(at->port, "GET", "/api/status", at->token).status == 200);
  const auto open_now =
      std::distance(fs::directory_iterator("/proc/" + std::to_string(serve.pid()) + "/fd"), fs::directory_iterator());
  rlimit original{};
  REQUIRE(prlimit(serve.pid(), RLIMIT_NOFILE, nullptr, &original) == 0);
  const rlimit scarce{static_cast<rlim_t>(open_now + 2), original.rlim_max};
  REQUIRE(prlimit(serve.pid(), RLIMIT_NOFILE, &scarce, nullptr) == 0);
  std::vector<std::unique_ptr<RawConnection>> waiting;  // queued by the kernel, never accepted
  for (int i = 0; i < 6; ++i) waiting.push_back(std::make_unique<RawConnection>(at->port));
  REQUIRE(eventually([&] { return serve.output().find("Too many open files") != std::string::npos; }, 10s));

  const std::size_t before = occurrences(serve.output(), "accept:");
  std::this_thread::sleep_for(2s);
  // Backing off from 50 ms to 1 s allows a handful of tries in 2 s; a loop retrying at once
  // logs thousands of lines.
  CHECK(occurrences(serve.output(), "accept:") - before <= 8);

  REQUIRE(prlimit(serve.pid(), RLIMIT_NOFILE, &original, nullptr) == 0);
  CHECK(eventually([&] { return http(at->port, "GET", "/api/status", at->token).status == 200; }, 10s));
  CHECK(serve.alive());
}
