#pragma once
// Pictures read by several detectors at once, one thread each, the results handed back in the
// order the pictures were handed in: for a teach, whose frames are known before any is read.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "semvtr/detector/detector.hpp"

namespace semvtr::experiment {

class FramePool {
 public:
  // One thread per detector once started (each detector used by its thread only); submit() waits
  // while `max_waiting` pictures (>= 1) wait to be read, so that memory stays bounded.
  FramePool(const std::vector<Detector*>& detectors, std::size_t max_waiting);
  ~FramePool();  // stops the threads once the pictures handed in are read; OpenCV's threads as before
  FramePool(const FramePool&) = delete;
  FramePool& operator=(const FramePool&) = delete;

  // Starts the detectors' threads; a thread that cannot start is an error after the others stop.
  void start();
  // The picture's number: 0, 1, 2, ... in the order of the calls (after start()).
  std::size_t submit(cv::Mat picture);
  // Every picture's detections by its number, once all are read; a detector's exception is
  // rethrown here (the first), and the pictures after it are not read.
  std::vector<std::vector<Detection>> results();

 private:
  void work(Detector& detector);
  void stop();

  std::vector<Detector*> detectors_;
  std::size_t max_waiting_;
  bool one_thread_each_;
  int opencv_threads_;  // OpenCV's thread count before, put back when the pool stops
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::pair<std::size_t, cv::Mat>> waiting_;
  std::vector<std::vector<Detection>> results_;
  std::size_t submitted_ = 0, read_ = 0;
  bool started_ = false, stopping_ = false;
  std::exception_ptr failure_;
  std::vector<std::thread> threads_;
};

}  // namespace semvtr::experiment
