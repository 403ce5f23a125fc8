#include "semvtr/detector/async_detector.hpp"

#include <chrono>
#include <exception>

#include "detail/stats.hpp"

namespace semvtr {
namespace {

double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace

struct AsyncDetector::Frame {
  cv::Mat bgr;
  std::uint64_t id = 0;
  double timestamp_s = 0;
  double submitted_s = 0;
};

struct AsyncDetector::Recorder : detail::StatsRecorder {};

AsyncDetector::AsyncDetector(std::unique_ptr<Detector> detector, ResultCallback on_result)
    : detector_(std::move(detector)), on_result_(std::move(on_result)), stats_(std::make_unique<Recorder>()) {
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
    stats_->submitted(slot_ != nullptr);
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
  return stats_->stats();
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
      stats_->failed(e.what());
      continue;
    }
    record(std::move(result), frame->submitted_s);
  }
}

void AsyncDetector::record(DetectionResult result, double submitted_s) {
  const double done = now_s();
  {
    std::lock_guard lock(mutex_);
    result.latency_ms = stats_->detected(submitted_s, done);
    latest_ = result;
  }
  if (on_result_) on_result_(result);
}

}  // namespace semvtr
