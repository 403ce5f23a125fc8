#include "experiment/frame_pool.hpp"

#include <algorithm>
#include <stdexcept>

#include <opencv2/core/utility.hpp>

namespace semvtr::experiment {

FramePool::FramePool(const std::vector<Detector*>& detectors, std::size_t max_waiting)
    : detectors_(detectors),
      max_waiting_(std::max<std::size_t>(1, max_waiting)),
      one_thread_each_(detectors.size() > 1),
      opencv_threads_(cv::getNumThreads()) {}

void FramePool::start() {
  if (started_) return;
  started_ = true;
  try {
    for (Detector* d : detectors_) threads_.emplace_back([this, d] { work(*d); });
  } catch (...) {
    stop();
    throw;
  }
}

FramePool::~FramePool() { stop(); }

void FramePool::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  if (one_thread_each_) cv::setNumThreads(opencv_threads_);
}

std::size_t FramePool::submit(cv::Mat picture) {
  if (!started_) throw std::logic_error("FramePool::submit before start()");
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return waiting_.size() < max_waiting_ || failure_; });
  const std::size_t n = submitted_++;
  if (!failure_) waiting_.emplace_back(n, std::move(picture));
  lock.unlock();
  changed_.notify_all();
  return n;
}

std::vector<std::vector<Detection>> FramePool::results() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return read_ == submitted_ || failure_; });
  if (failure_) {
    waiting_.clear();
    lock.unlock();
    stop();
    std::rethrow_exception(failure_);
  }
  results_.resize(submitted_);
  return std::move(results_);
}

void FramePool::work(Detector& detector) {
  // Several detectors on OpenCV's pool would share the cores that many times over.
  if (one_thread_each_) cv::setNumThreads(1);
  std::unique_lock lock(mutex_);
  while (true) {
    changed_.wait(lock, [&] { return !waiting_.empty() || stopping_; });
    if (waiting_.empty()) return;
    auto [n, picture] = std::move(waiting_.front());
    waiting_.pop_front();
    lock.unlock();
    changed_.notify_all();
    std::vector<Detection> found;
    std::exception_ptr error;
    try {
      found = detector.detect(picture);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error && !failure_) failure_ = error;
    if (results_.size() <= n) results_.resize(n + 1);
    results_[n] = std::move(found);
    ++read_;
    changed_.notify_all();
  }
}

}  // namespace semvtr::experiment
