#pragma once
// Runs a Detector on a thread of its own so that the control loop never waits for the CNN.
// One frame slot: a frame submitted while the previous one still waits replaces it (latest
// wins); frames are never queued, so a slow detector skips frames instead of falling behind.

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include <opencv2/core/mat.hpp>

#include "semvtr/core/detector_stats.hpp"
#include "semvtr/detector/detector.hpp"

namespace semvtr {

struct DetectionResult {
  std::uint64_t frame_id = 0;  // as given to submit()
  double timestamp_s = 0;      // as given to submit()
  std::vector<Detection> detections;
  double latency_ms = 0;  // from submit() to the result
};

class AsyncDetector {
 public:
  // Runs on the worker thread after each frame: keep it short.
  using ResultCallback = std::function<void(const DetectionResult&)>;

  // Takes the detector; starts no thread (see start()).
  explicit AsyncDetector(std::unique_ptr<Detector> detector, ResultCallback on_result = {});
  ~AsyncDetector();  // stop()
  AsyncDetector(const AsyncDetector&) = delete;
  AsyncDetector& operator=(const AsyncDetector&) = delete;

  void start();  // starts the worker thread; does nothing when it runs already
  void stop();   // finishes the frame in progress, drops a waiting one, joins the worker

  // Hands a frame over and returns at once. The pixels are shared, not copied: the caller
  // must not write to them afterwards (pass a clone of a reused buffer).
  void submit(cv::Mat bgr, std::uint64_t frame_id, double timestamp_s);

  std::optional<DetectionResult> latest() const;  // the newest result, if any
  DetectorStats stats() const;                    // for telemetry (semvtr/core/detector_stats.hpp)

 private:
  struct Frame;
  struct Recorder;
  void run();
  void record(DetectionResult result, double submitted_s);

  std::unique_ptr<Detector> detector_;
  ResultCallback on_result_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::unique_ptr<Frame> slot_;
  std::optional<DetectionResult> latest_;
  std::unique_ptr<Recorder> stats_;  // detail::StatsRecorder
  bool stopping_ = false;
  std::thread worker_;
};

}  // namespace semvtr
