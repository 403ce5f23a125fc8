#include "semvtr/detector/async_detector.hpp"

#include <chrono>
#include <exception>

namespace semvtr {
namespace {

constexpr double kSmoothing = 0.1;  // weight of the newest sample: about 10 frames of memory

double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

void smooth(double& average, double sample, bool first) {
  average = first ? sample : average + kSmoothing * (sample - average);
}

}  // namespace

struct AsyncDetector::Frame {
  cv::Mat bgr;
  std::uint64_t id = 0;
  double timestamp_s = 0;
  double submitted_s = 0;
};

AsyncDetector::AsyncDetector(std::unique_ptr<Detector> detector, ResultCallback on_result)
    : detector_(std::move(detector)), on_result_(std::move(on_result)) {
  if (!detector_) throw std::invalid_argument("AsyncDetector: no detector");
}

AsyncDetector::~AsyncDetector() { stop(); }

void AsyncDetector::start() {
  std::lock_guard lock(mutex_);
  if (worker_.joinable()) return;
  stopping_ = false;
  worker_ = std::thread([this] { run(); });
}

void AsyncDetector::stop() {
  {
    std::lock_guard lock(mutex_);
    if (!worker_.joinable()) return;
    stopping_ = true;
    slot_.reset();
  }
  wake_.notify_all();
  worker_.join();
}

void AsyncDetector::submit(cv::Mat bgr, std::uint64_t frame_id, double timestamp_s) {
  auto frame = std::make_unique<Frame>(Frame{std::move(bgr), frame_id, timestamp_s, now_s()});
  {
    std::lock_guard lock(mutex_);
    ++stats_.submitted;
    if (slot_) ++stats_.skipped;
    slot_ = std::move(frame);
  }
  wake_.notify_one();
}

std::optional<DetectionResult> AsyncDetector::latest() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

DetectorStats AsyncDetector::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

void AsyncDetector::run() {
  for (;;) {
    std::unique_ptr<Frame> frame;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || slot_; });
      if (stopping_) return;
      frame = std::move(slot_);
    }
    DetectionResult result{frame->id, frame->timestamp_s, {}, 0};
    try {
      result.detections = detector_->detect(frame->bgr);
    } catch (const std::exception& e) {  // a bad frame must not end detection: count, report
      std::lock_guard lock(mutex_);
      ++stats_.failed;
      stats_.last_error = e.what();
      continue;
    }
    record(std::move(result), frame->submitted_s);
  }
}

void AsyncDetector::record(DetectionResult result, double submitted_s) {
  const double done = now_s();
  result.latency_ms = 1000 * (done - submitted_s);
  {
    std::lock_guard lock(mutex_);
    const bool first = stats_.detected == 0;
    smooth(stats_.latency_ms, result.latency_ms, first);
    if (last_done_s_ >= 0 && done > last_done_s_)
      smooth(stats_.rate_hz, 1.0 / (done - last_done_s_), stats_.detected == 1);
    last_done_s_ = done;
    ++stats_.detected;
    latest_ = result;
  }
  if (on_result_) on_result_(result);
}

}  // namespace semvtr
