#include <cmath>
#include <numbers>
#include <thread>

#include <catch2/catch.hpp>

#include "semvtr/drone/simulated_drone.hpp"

using namespace semvtr;
using namespace std::chrono_literals;

namespace {

SimulatedDroneOptions fast(double time_scale, bool images = false) {
  SimulatedDroneOptions o;
  o.time_scale = time_scale;
  o.render_images = images;
  return o;
}

// Waits (wall clock, bounded) until `done` holds.
template <class Pred> bool eventually(Pred done, std::chrono::milliseconds limit = 10s) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

}  // namespace

TEST_CASE("a running simulated drone delivers frames one detector period apart", "[simulated_drone]") {
  SimulatedDrone drone(default_world(), fast(4, true));
  CHECK(drone.describe() == "simulator (sfu-arena)");
  CHECK(drone.camera() == CameraSize{856, 480});
  drone.reset({2.5, 3.0, 1.5, std::numbers::pi / 2});
  drone.start();
  std::vector<Frame> frames;
  for (int i = 0; i < 4; ++i) {
    auto f = drone.next_frame(1s);
    REQUIRE(f);
    frames.push_back(std::move(*f));
  }
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const double gap = frames[i].timestamp_s - frames[i - 1].timestamp_s;
    CHECK(std::fmod(gap + 1e-9, 1.0 / 15) < 1e-6);  // whole periods (latest-wins may skip one)
    CHECK(gap > 0);
  }
  CHECK(frames[0].detections.has_value());
  CHECK(frames[0].image.cols == 856);
  REQUIRE(frames[0].T_world_body);
  CHECK(frames[0].T_world_body->y == Approx(3.0).margin(0.05));
  drone.stop();
}

TEST_CASE("without the detector model the frames carry the picture alone, as a camera's", "[simulated_drone]") {
  SimulatedDroneOptions options = fast(4, true);
  options.model_detections = false;
  SimulatedDrone drone(default_world(), options);
  drone.reset({2.5, 3.0, 1.5, std::numbers::pi / 2});  // facing objects the model would see
  drone.start();
  const auto f = drone.next_frame(1s);
  REQUIRE(f);
  CHECK_FALSE(f->detections.has_value());
  CHECK(f->image.size() == cv::Size(856, 480));
  CHECK(f->T_world_body.has_value());
}

TEST_CASE("the detector model can only be left out when the picture is rendered", "[simulated_drone]") {
  SimulatedDroneOptions options = fast(1, false);
  options.model_detections = false;
  CHECK_THROWS_WITH(SimulatedDrone(default_world(), options),
                    Catch::Contains("without model_detections the frames need render_images"));
}

TEST_CASE("next_frame waits at most its timeout and returns at once after stop", "[simulated_drone]") {
  SimulatedDrone drone(default_world(), fast(1));
  CHECK_FALSE(drone.next_frame(20ms));  // not started: nothing comes
  drone.start();
  CHECK(drone.next_frame(1s));
  drone.stop();
  CHECK_FALSE(drone.running());
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_FALSE(drone.next_frame(5s));
  CHECK(std::chrono::steady_clock::now() - t0 < 1s);
}

TEST_CASE("a command holds for command_timeout, then the drone hovers", "[simulated_drone]") {
  SimulatedDroneOptions options = fast(1);
  options.command_timeout = 1000ms;
  SimulatedDrone drone(default_world(), options);
  drone.reset({2.0, 3.0, 1.5, 0.0});
  drone.start();
  drone.command({0.3, 0, 0, 0});
  const double t0 = drone.time_s();
  REQUIRE(eventually([&] { return drone.time_s() >= t0 + 0.3; }));
  CHECK(drone.telemetry().speed_x_mps > 0.15);  // 0.3 * (1 - exp(-0.3 / 0.25)) = 0.21
  CHECK(drone.telemetry().flying_state == FlyingState::flying);
  CHECK(eventually([&] { return drone.telemetry().flying_state == FlyingState::hovering; }, 3s));
  CHECK(std::hypot(drone.telemetry().speed_x_mps, drone.telemetry().speed_y_mps) < 0.1);
  drone.stop();
}

TEST_CASE("emergency takes effect at once while the drone runs", "[simulated_drone]") {
  SimulatedDrone drone(default_world(), fast(1, true));
  drone.reset({2.0, 3.0, 1.5, 0.0});
  drone.start();
  drone.command({0.5, 0, 0, 0});
  REQUIRE(drone.next_frame(1s));
  drone.emergency();
  CHECK(drone.telemetry().flying_state == FlyingState::emergency);
  CHECK(drone.ground_truth().z == 0);
}

TEST_CASE("the autopilot flies the teach path inside the running drone", "[simulated_drone]") {
  SimulatedDrone drone(default_world(), fast(40));
  drone.start();
  drone.start_autopilot();
  CHECK(drone.autopilot_active());
  drone.command({0, 1, 0, 0});  // ignored while the autopilot flies
  REQUIRE(eventually([&] { return !drone.autopilot_active(); }, 20s));
  drone.stop();
  CHECK_FALSE(drone.failure());
  const Pose end = drone.ground_truth();
  CHECK(end.x == Approx(7.5).margin(0.06));
  CHECK(end.y == Approx(2.4).margin(0.06));
  REQUIRE(drone.autopilot_progress_m());
  CHECK(*drone.autopilot_progress_m() == Approx(TeachPath(drone.world().teach).length_m()).margin(0.05));
  CHECK(drone.time_s() == Approx(TeachAutopilot(drone.world()).duration_s()).epsilon(0.1));
}

TEST_CASE("a reset to a repeat start hovers there", "[simulated_drone]") {
  SimulatedDrone drone(default_world(), fast(1));
  const Pose start = drone.reset_to_repeat_start();
  CHECK(drone.ground_truth() == start);
  CHECK(drone.telemetry().flying_state == FlyingState::hovering);
  const Point2 first = drone.world().teach.path[0];
  CHECK(std::hypot(start.x - first.x, start.y - first.y) <= drone.world().repeat.start_radius_m);
}

TEST_CASE("frames not taken are dropped oldest first, so the next one is recent", "[simulated_drone]") {
  SimulatedDrone drone(default_world(), fast(4));
  drone.start();
  REQUIRE(eventually([&] { return drone.time_s() > 1.0; }));  // 15 frames produced, none taken
  const double now = drone.time_s();
  const auto f = drone.next_frame(0ms);
  REQUIRE(f);
  CHECK(f->timestamp_s >= now - 2.0 / 15 - 1e-9);  // at most max_queued_frames (2) were kept
  drone.stop();
}

TEST_CASE("a camera latency delivers each frame that many detector periods after its exposure", "[simulated_drone]") {
  // 200 ms at 15 frames/s is 3 periods: the frame exposed at the first step (1/15 s) arrives
  // with the fourth (4/15 s), stamped with its arrival; without latency it arrives at once.
  const auto first_timestamp = [](double latency_ms) {
    World w = default_world();
    w.camera.latency_ms = latency_ms;
    SimulatedDrone drone(w, fast(1));  // real time: two queued frames are 133 ms of slack
    drone.reset({2.5, 3.0, 1.5, 0});
    drone.start();
    const auto f = drone.next_frame(2s);
    REQUIRE(f);
    return f->timestamp_s;
  };
  CHECK(first_timestamp(0) == Approx(1.0 / 15));
  CHECK(first_timestamp(200) == Approx(4.0 / 15));
  CHECK(first_timestamp(210) == Approx(5.0 / 15));  // rounded up to whole periods
}
