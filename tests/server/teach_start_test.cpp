// Starting a teach: its route folder is created (mkdir, writes, fsyncs) without the pipeline
// lock, which the control loop's tick also takes, so a slow disk never stalls the loop. Meanwhile
// a second mission is refused at once, and a stop cancels the teach and removes its route.
// The disk is held by a store whose create() waits on a gate; nothing here depends on timing:
// the 10 s bounds are only reached when a call waits for the lock, i.e. when the test fails.

#include <future>
#include <optional>

#include <catch2/catch.hpp>

#include "semvtr/server/pipeline.hpp"
#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using semvtr::server::MissionError;
using semvtr::server::Pilot;
using semvtr::server::Pipeline;
using namespace std::chrono_literals;

namespace {

constexpr auto kBound = 10s;

// A route store whose create() signals that it was entered, then waits until opened.
class GatedStore : public RouteStore {
 public:
  using RouteStore::RouteStore;
  std::unique_ptr<RouteWriter> create(const std::string& id, const std::string& name, CameraSize camera,
                                      const nlohmann::json& config) override {
    {
      std::unique_lock lock(mutex_);
      entered_ = true;
      cv_.notify_all();
      cv_.wait(lock, [this] { return open_; });
    }
    return RouteStore::create(id, name, camera, config);
  }
  bool wait_entered() {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, kBound, [this] { return entered_; });
  }
  void open() {
    {
      std::lock_guard lock(mutex_);
      open_ = true;
    }
    cv_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool entered_ = false, open_ = false;
};

// A pipeline (not started: teach needs no tick) over the gated store, with the first teach
// held inside create().
struct HeldTeach {
  TempDir dir;
  GatedStore store{dir.path};
  server::Hub hub;
  std::shared_ptr<FakeVehicle> vehicle = std::make_shared<FakeVehicle>();
  Pipeline pipeline{vehicle, store, hub, server::PipelineConfig{}};
  std::future<RouteManifest> teach;

  HeldTeach() {
    teach = std::async(std::launch::async, [this] { return pipeline.teach("Lab loop", Pilot::manual); });
    REQUIRE(store.wait_entered());
  }
  ~HeldTeach() {
    store.open();  // whatever failed, nothing stays blocked
    if (teach.valid()) teach.wait();
  }
  // Runs `f` on another thread; false if it did not return within the bound (it waits for the lock).
  template <class F> bool answers(F f) {
    auto call = std::async(std::launch::async, std::move(f));
    const bool answered = call.wait_for(kBound) == std::future_status::ready;
    if (!answered) store.open();  // lets the teach go so that the call and the test end
    call.get();
    return answered;
  }
};

}  // namespace

TEST_CASE("a teach creates its route folder without holding the pipeline lock", "[server][mission]") {
  HeldTeach held;
  nlohmann::json status;
  CHECK(held.answers([&] { status = held.pipeline.status(); }));
  CHECK(status["mission"]["starting"] == "teach");
  CHECK(held.pipeline.route_in_use("lab-loop"));  // a DELETE meanwhile is refused
  held.store.open();
  CHECK(held.teach.get().id == "lab-loop");
  CHECK(held.store.list().size() == 1u);
  CHECK(held.vehicle->telemetry().flying_state == FlyingState::hovering);
}

TEST_CASE("a second teach while the first creates its route is refused at once, and one route is made",
          "[server][mission]") {
  HeldTeach held;
  std::optional<MissionError> refusal;  // caught there, checked here: Catch2 asserts on one thread
  CHECK(held.answers([&] {
    try {
      held.pipeline.teach("Other loop", Pilot::manual);
    } catch (const MissionError& e) {
      refusal = e;
    }
  }));
  REQUIRE(refusal);
  CHECK(refusal->kind == MissionError::Kind::conflict);
  CHECK(std::string(refusal->what()) == "a teach is starting (its route is being created): wait or stop it");
  held.store.open();
  CHECK(held.teach.get().id == "lab-loop");
  const auto routes = held.store.list();
  REQUIRE(routes.size() == 1u);
  CHECK(routes[0].id == "lab-loop");
}

TEST_CASE("a land while a teach creates its route cancels the teach and removes its route", "[server][mission]") {
  HeldTeach held;
  CHECK(held.answers([&] { held.pipeline.land(); }));
  held.store.open();
  try {
    held.teach.get();
    FAIL("the teach started after the land");
  } catch (const MissionError& e) {
    CHECK(e.kind == MissionError::Kind::conflict);
    CHECK(std::string(e.what()) == "teach cancelled before it started: landing");
  }
  CHECK(std::filesystem::is_empty(held.dir.path / "routes"));            // no route, no staging folder
  CHECK(held.vehicle->telemetry().flying_state == FlyingState::landed);  // never took off
  CHECK(held.pipeline.status()["mission"]["starting"].is_null());
  CHECK_NOTHROW(held.pipeline.teach("Lab loop", Pilot::manual));  // the next teach starts
}

TEST_CASE("a teach/stop while a teach creates its route cancels the teach and removes its route", "[server][mission]") {
  HeldTeach held;
  RouteManifest stopped;
  CHECK(held.answers([&] { stopped = held.pipeline.stop_teach(); }));
  CHECK(stopped.id == "lab-loop");
  CHECK(stopped.keyframe_count == 0);
  held.store.open();
  CHECK_THROWS_WITH(held.teach.get(), "teach cancelled before it started: stopped by the operator before take-off");
  CHECK(std::filesystem::is_empty(held.dir.path / "routes"));
  CHECK(held.vehicle->telemetry().flying_state == FlyingState::landed);
}

TEST_CASE("a shutdown while a teach creates its route refuses the teach as unavailable and removes its route",
          "[server][mission]") {
  HeldTeach held;
  CHECK(held.answers([&] { held.pipeline.shutdown_flight(std::chrono::milliseconds(0)); }));
  held.store.open();
  try {
    held.teach.get();
    FAIL("the teach started during the shutdown");
  } catch (const MissionError& e) {
    CHECK(e.kind == MissionError::Kind::unavailable);  // 503, as every order during a shutdown
  }
  CHECK(std::filesystem::is_empty(held.dir.path / "routes"));
  CHECK(held.vehicle->telemetry().flying_state == FlyingState::landed);
}
