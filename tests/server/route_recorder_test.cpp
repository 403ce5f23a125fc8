// The route writer thread: a bounded queue between the control loop and the disk. Keyframes
// are refused (never lost silently) beyond its bound, thumbnails go first when frames pile up,
// a failed write keeps exactly what came before it, and close() writes the manifest last.

#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "detail/route_recorder.hpp"
#include "support.hpp"

using namespace semvtr;
using namespace semvtr::test;
using semvtr::server::detail::RecorderConfig;
using semvtr::server::detail::RouteRecorder;
using namespace std::chrono_literals;

namespace {

// A RouteWriter that holds every append until opened, and can fail one append (a transient fault).
class GatedWriter : public RouteWriter {
 public:
  explicit GatedWriter(std::optional<std::int64_t> fail_at = {}) : fail_at_(fail_at) {}
  void append(const Keyframe&, const std::vector<std::uint8_t>& jpeg) override {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [this] { return open_; });
    if (fail_at_ && calls_++ == *fail_at_)
      throw StoreError(StoreError::Kind::io, "routes/r/keyframes.bin: cannot write: File too large");
    thumbnails_.push_back(!jpeg.empty());
    ++count_;
  }
  std::int64_t count() const override { return count_; }
  RouteManifest finish(const nlohmann::json& metadata) override {
    RouteManifest m;
    m.id = std::string("r");  // not from a literal: GCC 12 warns falsely (-Wrestrict)
    m.keyframe_count = count_;
    m.complete = true;
    m.metadata = metadata;
    return m;
  }
  void open() {
    {
      std::lock_guard lock(mutex_);
      open_ = true;
    }
    cv_.notify_all();
  }
  std::vector<bool> thumbnails() const {
    std::lock_guard lock(mutex_);
    return thumbnails_;
  }

 private:
  const std::optional<std::int64_t> fail_at_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool open_ = false;
  std::int64_t count_ = 0, calls_ = 0;
  std::vector<bool> thumbnails_;
};

// A store holding route "r", so that the recorder sees its folder.
struct Store {
  Store() : store(dir.path / "data") { store.create("r", "r", {320, 240}, nlohmann::json::object()); }
  TempDir dir;
  RouteStore store;
};

Keyframe keyframe(double t) {
  Keyframe k;
  k.timestamp_s = t;
  k.scene.objects = {{56, "chair", {40, 100, 90, 200}, 0.9f}};
  return k;
}

const cv::Mat kImage(240, 320, CV_8UC3, cv::Scalar(90, 120, 150));

}  // namespace

TEST_CASE("the route writer refuses a keyframe beyond its queue's bound and loses none it took", "[server][recorder]") {
  Store s;
  auto writer = std::make_unique<GatedWriter>();
  GatedWriter& gate = *writer;
  RouteRecorder recorder(std::move(writer), s.store, "r", RecorderConfig{3, 64u << 20, 320, 75});
  recorder.start();
  for (int i = 0; i < 3; ++i) REQUIRE(recorder.push(keyframe(i), {}));
  CHECK_FALSE(recorder.push(keyframe(3), {}));
  CHECK(recorder.queued() == 3);
  recorder.close(nlohmann::json::object());
  CHECK_FALSE(recorder.wait_closed(50ms));  // the manifest waits for the queue
  gate.open();
  REQUIRE(recorder.wait_closed(5s));
  const auto result = recorder.result();
  REQUIRE(result.manifest);
  CHECK(result.manifest->keyframe_count == 3);
  CHECK(result.written == 3);
  CHECK_FALSE(result.fault);
}

TEST_CASE("frames piling up for their thumbnails lose the thumbnail first, never the keyframe", "[server][recorder]") {
  Store s;
  auto writer = std::make_unique<GatedWriter>();
  GatedWriter& gate = *writer;
  const std::size_t one_image = kImage.total() * kImage.elemSize();
  RouteRecorder recorder(std::move(writer), s.store, "r", RecorderConfig{16, one_image, 320, 75});
  recorder.start();
  for (int i = 0; i < 3; ++i) REQUIRE(recorder.push(keyframe(i), kImage));
  gate.open();
  recorder.close(nlohmann::json::object());
  REQUIRE(recorder.wait_closed(5s));
  CHECK(gate.thumbnails() == std::vector<bool>{true, false, false});
  CHECK(recorder.result().written == 3);
  const auto warnings = recorder.take_warnings();
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0].find("without a thumbnail") != std::string::npos);
}

TEST_CASE("a failed write is a fault that keeps exactly the keyframes before it", "[server][recorder]") {
  Store s;
  auto writer = std::make_unique<GatedWriter>(2);
  writer->open();
  RouteRecorder recorder(std::move(writer), s.store, "r", RecorderConfig{});
  recorder.start();
  for (int i = 0; i < 5; ++i) REQUIRE(recorder.push(keyframe(i), {}));
  recorder.close({{"end", "test"}});
  REQUIRE(recorder.wait_closed(5s));
  const auto result = recorder.result();
  REQUIRE(result.fault);
  CHECK(*result.fault == "cannot write keyframe 2: routes/r/keyframes.bin: cannot write: File too large");
  CHECK(result.written == 2);
  REQUIRE(result.manifest);  // the route is still finished with what reached the disk
  CHECK(result.manifest->keyframe_count == 2);
}

TEST_CASE("a route folder removed while being taught is a fault, not appends to a deleted file", "[server][recorder]") {
  Store s;
  auto writer = std::make_unique<GatedWriter>();
  writer->open();
  RouteRecorder recorder(std::move(writer), s.store, "r", RecorderConfig{});
  recorder.start();
  REQUIRE(recorder.push(keyframe(0), {}));
  REQUIRE(eventually([&] { return recorder.written() == 1; }, 5s));
  s.store.remove("r");
  REQUIRE(recorder.push(keyframe(1), {}));
  REQUIRE(eventually([&] { return recorder.fault().has_value(); }, 5s));
  CHECK(recorder.fault()->find("cannot write keyframe 1: the route folder was removed") == 0);
  CHECK(recorder.written() == 1);
}

TEST_CASE("non-finite telemetry is left out of a stored keyframe", "[server][recorder]") {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  Keyframe k = keyframe(1.5);
  k.T_world_body = Pose{nan, 0, 1, 0};
  k.heading_rad = nan;
  k.altitude_m = std::numeric_limits<double>::infinity();
  k.scene.objects.push_back({62, "tv", {float(nan), 60, 280, 120}, 0.8f});
  std::vector<std::string> notes;
  const auto stored = server::detail::storable_keyframe(k, notes);
  REQUIRE(stored);
  CHECK_FALSE(stored->T_world_body);
  CHECK_FALSE(stored->heading_rad);
  CHECK_FALSE(stored->altitude_m);
  CHECK(stored->scene.objects == keyframe(1.5).scene.objects);
  CHECK(stored->timestamp_s == 1.5);
  CHECK(notes.size() == 4);
  k.timestamp_s = nan;
  CHECK_FALSE(server::detail::storable_keyframe(k, notes));
}
