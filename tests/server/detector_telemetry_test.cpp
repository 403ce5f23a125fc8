// The detector's own rate, latency and skipped frames in the telemetry and the status: a real
// AsyncDetector around a detector that takes 80 ms a frame, behind frames that come at 30 Hz
// with images but no detections (as a real camera's do), or behind the simulator told to leave
// its world's detector model out (`serve --drone sim --model`). Simulated frames otherwise come
// with their detections: then the detector is not in use and "detector" is null.

#include <chrono>
#include <thread>

#include <catch2/catch.hpp>

#include "semvtr/detector/async_detector.hpp"
#include "semvtr/drone/simulated_drone.hpp"
#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

constexpr double kDetectMs = 80;  // slower than the 33 ms between frames: frames are skipped

// Sees a chair in every frame, kDetectMs after being asked.
class SlowDetector : public Detector {
 public:
  std::vector<Detection> detect(const cv::Mat&) override {
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(kDetectMs));
    return {{56, "chair", {10, 10, 50, 50}, 0.9f}};
  }
  std::string describe() const override { return "slow"; }
};

std::shared_ptr<AsyncDetector> slow_async_detector() {
  auto d = std::make_shared<AsyncDetector>(std::make_unique<SlowDetector>());
  d->start();
  return d;
}

// Rate, latencies and counts a detector of kDetectMs behind 30 Hz frames can have.
void check_sane(const json& d) {
  INFO(d.dump());
  REQUIRE(d.is_object());
  CHECK(d["rate_hz"].get<double>() > 2);
  CHECK(d["rate_hz"].get<double>() <= 1000 / kDetectMs + 0.5);  // it cannot go faster
  CHECK(d["latency_ms"].get<double>() >= kDetectMs);
  CHECK(d["latency_ms"].get<double>() < 1000);
  CHECK(d["last_latency_ms"].get<double>() >= kDetectMs);
  CHECK(d["last_latency_ms"].get<double>() < 1000);
  const auto submitted = d["submitted"].get<std::uint64_t>();
  const auto accounted = d["detected"].get<std::uint64_t>() + d["skipped"].get<std::uint64_t>();
  CHECK(d["skipped"].get<std::uint64_t>() >= 1);
  CHECK(d["failed"] == 0);
  CHECK(d["last_error"] == "");
  // Every frame is detected, skipped, or still in the slot or in the detector.
  CHECK(submitted >= accounted);
  CHECK(submitted <= accounted + 2);
}

// The telemetry and the status show the detector's figures, and the detections the pipeline
// streams are its chair (at its box), nothing else.
void check_detector_in_use(const TestServer& s) {
  WsClient c(s.port(), {{"Authorization", s.obs()}});
  REQUIRE(c.connected());
  const auto telemetry = c.read_type("telemetry", 2s);
  REQUIRE(telemetry);
  check_sane((*telemetry)["detector"]);
  check_sane(http(s.port(), "GET", "/api/status", s.obs()).json()["detector"]);
  const auto d = c.read_type("detections", 2s);
  REQUIRE(d);
  REQUIRE((*d)["objects"].size() == 1);
  CHECK((*d)["objects"][0]["class_name"] == "chair");
  CHECK((*d)["objects"][0]["box"] == json::array({10, 10, 50, 50}));
}

}  // namespace

TEST_CASE("a running detector reports its rate, latency and skipped frames", "[server][detector]") {
  auto detector = slow_async_detector();
  TestServer s(std::make_shared<FakeVehicle>(30, true, false), {}, server::latest_result_detector(detector));
  REQUIRE(eventually([&] { return detector->stats().detected >= 8; }, 5s));

  check_detector_in_use(s);
}

TEST_CASE("frames that come with detections leave the detector unused: null", "[server][detector]") {
  auto detector = slow_async_detector();
  TestServer s(nullptr, {}, server::latest_result_detector(detector));
  WsClient c(s.port(), {{"Authorization", s.obs()}});
  REQUIRE(c.connected());
  const auto telemetry = c.read_type("telemetry", 2s);
  REQUIRE(telemetry);
  REQUIRE(telemetry->contains("detector"));
  CHECK((*telemetry)["detector"].is_null());
  CHECK((*telemetry)["flying_state"] == "landed");
  CHECK(http(s.port(), "GET", "/api/status", s.obs()).json()["detector"].is_null());
  CHECK(detector->stats().submitted == 0);
}

TEST_CASE("the simulator without its detector model feeds the detector its rendered camera",
          "[server][detector][sim]") {
  auto detector = slow_async_detector();
  SimulatedDroneOptions options;
  options.model_detections = false;
  options.rate_hz = 30;  // faster than the detector: frames are skipped
  auto drone = std::make_shared<SimulatedDrone>(default_world(), options);
  drone->start();
  TestServer s(drone, {}, server::latest_result_detector(detector));
  REQUIRE(eventually([&] { return detector->stats().detected >= 8; }, 10s));

  check_detector_in_use(s);  // and none of the world's modelled objects
}
