// AsyncDetector with a detector the test controls: each detect() waits until the test lets
// it finish, so which frames are detected and which are skipped is deterministic.

#include <condition_variable>
#include <mutex>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "detail/stats.hpp"
#include "semvtr/detector/async_detector.hpp"

using namespace semvtr;

namespace {

// Reports the frame's first pixel as a detection's confidence, after the test releases it.
class GatedDetector : public Detector {
 public:
  struct Gate {
    std::mutex m;
    std::condition_variable cv;
    int started = 0, released = 0;

    void release(int n = 1) {
      {
        std::lock_guard l(m);
        released += n;
      }
      cv.notify_all();
    }
    void wait_started(int n) {
      std::unique_lock l(m);
      cv.wait(l, [&] { return started >= n; });
    }
  };

  explicit GatedDetector(Gate& gate) : gate_(gate) {}

  std::vector<Detection> detect(const cv::Mat& bgr) override {
    std::unique_lock l(gate_.m);
    const int me = ++gate_.started;
    gate_.cv.notify_all();
    gate_.cv.wait(l, [&] { return gate_.released >= me; });
    if (bgr.empty()) throw std::runtime_error("empty frame");
    return {{0, "person", {0, 0, 1, 1}, float(bgr.at<cv::Vec3b>(0, 0)[0])}};
  }
  std::string describe() const override { return "gated"; }

 private:
  Gate& gate_;
};

cv::Mat frame(int value) { return cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(value)); }

// Collects results delivered on the worker thread.
struct Results {
  std::mutex m;
  std::condition_variable cv;
  std::vector<DetectionResult> got;

  AsyncDetector::ResultCallback callback() {
    return [this](const DetectionResult& r) {
      {
        std::lock_guard l(m);
        got.push_back(r);
      }
      cv.notify_all();
    };
  }
  void wait_for(std::size_t n) {
    std::unique_lock l(m);
    cv.wait(l, [&] { return got.size() >= n; });
  }
};

}  // namespace

TEST_CASE("a submitted frame is detected on the worker and reported with its id and time") {
  GatedDetector::Gate gate;
  Results results;
  AsyncDetector async(std::make_unique<GatedDetector>(gate), results.callback());
  async.start();
  async.submit(frame(7), 42, 1.5);
  gate.release();
  results.wait_for(1);
  REQUIRE(results.got.size() == 1u);
  CHECK(results.got[0].frame_id == 42u);
  CHECK(results.got[0].timestamp_s == 1.5);
  CHECK(results.got[0].detections.at(0).confidence == 7.0f);
  REQUIRE(async.latest().has_value());
  CHECK(async.latest()->frame_id == 42u);
}

TEST_CASE("frames submitted while the detector is busy: only the latest waits, others skip") {
  GatedDetector::Gate gate;
  Results results;
  AsyncDetector async(std::make_unique<GatedDetector>(gate), results.callback());
  async.start();
  async.submit(frame(1), 1, 0.0);
  gate.wait_started(1);  // frame 1 is being detected
  for (int i = 2; i <= 5; ++i) async.submit(frame(i), std::uint64_t(i), 0.0);
  gate.release(2);
  results.wait_for(2);
  CHECK(results.got[0].frame_id == 1u);
  CHECK(results.got[1].frame_id == 5u);
  const DetectorStats s = async.stats();
  CHECK(s.submitted == 5u);
  CHECK(s.skipped == 3u);
  CHECK(s.detected == 2u);
}

TEST_CASE("submit never waits for detection") {
  GatedDetector::Gate gate;
  AsyncDetector async(std::make_unique<GatedDetector>(gate));
  async.start();
  async.submit(frame(1), 1, 0.0);
  gate.wait_started(1);
  // The detector is blocked; were submit() to wait for it, this would never return.
  for (int i = 0; i < 100; ++i) async.submit(frame(2), 2, 0.0);
  CHECK(async.stats().skipped == 99u);
  gate.release(2);
}

TEST_CASE("a frame submitted before start() is detected once started") {
  GatedDetector::Gate gate;
  Results results;
  AsyncDetector async(std::make_unique<GatedDetector>(gate), results.callback());
  async.submit(frame(3), 9, 0.0);
  gate.release();
  async.start();
  results.wait_for(1);
  CHECK(results.got[0].frame_id == 9u);
}

TEST_CASE("a detector failure is counted and reported, and detection goes on") {
  GatedDetector::Gate gate;
  Results results;
  AsyncDetector async(std::make_unique<GatedDetector>(gate), results.callback());
  async.start();
  gate.release(2);
  async.submit(cv::Mat(), 1, 0.0);
  gate.wait_started(1);
  async.submit(frame(4), 2, 0.0);
  results.wait_for(1);
  const DetectorStats s = async.stats();
  CHECK(s.failed == 1u);
  CHECK(s.last_error == "empty frame");
  CHECK(results.got[0].frame_id == 2u);
}

TEST_CASE("rate and latency are reported once frames are detected") {
  GatedDetector::Gate gate;
  Results results;
  AsyncDetector async(std::make_unique<GatedDetector>(gate), results.callback());
  async.start();
  gate.release(3);
  for (std::uint64_t i = 1; i <= 3; ++i) {
    async.submit(frame(1), i, 0.0);
    results.wait_for(i);
  }
  const DetectorStats s = async.stats();
  CHECK(s.detected == 3u);
  CHECK(s.rate_hz > 0);
  CHECK(s.latency_ms > 0);
  CHECK(results.got[2].latency_ms > 0);
}

TEST_CASE("stop() joins the worker and a stopped detector can start again") {
  GatedDetector::Gate gate;
  Results results;
  AsyncDetector async(std::make_unique<GatedDetector>(gate), results.callback());
  async.start();
  async.stop();
  async.stop();  // twice is harmless
  gate.release();
  async.start();
  async.submit(frame(5), 3, 0.0);
  results.wait_for(1);
  CHECK(results.got[0].frame_id == 3u);
}

TEST_CASE("detector stats by hand: counts, smoothed latency and rate, the last latency") {
  detail::StatsRecorder r;
  r.submitted(false);
  r.submitted(true);  // replaced a waiting frame
  r.submitted(false);
  CHECK(r.stats().submitted == 3u);
  CHECK(r.stats().skipped == 1u);
  CHECK(r.detected(0.0, 0.05) == Approx(50));
  CHECK(r.stats().latency_ms == Approx(50));
  CHECK(r.stats().rate_hz == 0);  // one result: no interval yet
  CHECK(r.detected(0.1, 0.2) == Approx(100));
  CHECK(r.stats().latency_ms == Approx(55));  // 50 + 0.1 * (100 - 50)
  CHECK(r.stats().last_latency_ms == Approx(100));
  CHECK(r.stats().rate_hz == Approx(1 / 0.15));  // first interval taken as it is
  r.detected(0.25, 0.3);
  CHECK(r.stats().latency_ms == Approx(54.5));  // 55 + 0.1 * (50 - 55)
  CHECK(r.stats().last_latency_ms == Approx(50));
  CHECK(r.stats().rate_hz == Approx(7.0));  // 6.667 + 0.1 * (10 - 6.667)
  CHECK(r.stats().detected == 3u);
  r.failed("bad frame");
  CHECK(r.stats().failed == 1u);
  CHECK(r.stats().last_error == "bad frame");
}
