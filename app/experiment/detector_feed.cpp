#include "experiment/detector_feed.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/core/utility.hpp>

#include "experiment/stats.hpp"
#include "semvtr/drone/teach_path.hpp"

namespace semvtr::experiment {
namespace {

double step_of(const World& world, bool real) {
  // The modelled detector keeps its own rate as the step (every existing figure); a real one
  // steps at the camera's rate so that its latency is resolved finer than its period.
  return 1.0 / std::max(1.0, real ? world.camera.fps : world.detector.rate_hz);
}

template <class F> double elapsed_ms(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

DetectorFeed::DetectorFeed(const World& world, const DetectorInLoop* real)
    : real_(real),
      step_s_(step_of(world, real != nullptr)),
      delay_steps_(static_cast<long>(std::ceil(world.camera.latency_ms / 1000.0 / step_s_ - 1e-9))) {
  if (real_) schedule_.emplace(real_->timing, step_s_);
}

std::vector<Detection> DetectorFeed::read(Simulator& sim) {
  auto detections = real_ ? real_->detector.detect(sim.render()) : sim.detect();
  ++frames_;
  detections_ += static_cast<long>(detections.size());
  return detections;
}

std::optional<std::vector<Detection>> DetectorFeed::next(Simulator& sim) {
  auto result = undelayed(sim);
  if (delay_steps_ <= 0) return result;
  const long k = delay_step_++;
  if (result) delayed_.emplace_back(k + delay_steps_, std::move(*result));
  if (delayed_.empty() || delayed_.front().first > k) return std::nullopt;
  auto out = std::move(delayed_.front().second);
  delayed_.pop_front();
  return out;
}

std::optional<std::vector<Detection>> DetectorFeed::undelayed(Simulator& sim) {
  if (!schedule_) return read(sim);
  const long k = step_++;
  const DetectorSchedule::Step s = schedule_->next();
  if (s.read) pending_.emplace_back(k, read(sim));
  if (!s.result_of) return std::nullopt;
  while (pending_.front().first != *s.result_of) pending_.pop_front();  // superseded results
  auto out = std::move(pending_.front().second);
  pending_.pop_front();
  return out;
}

DetectorMeasurement measure_detector(Detector& detector, const World& world, int frames) {
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);  // the rate one core sustains, whatever else runs
  Simulator sim(world, 0);
  const TeachPath path(world.teach);
  std::vector<double> detect_ms, render_ms;
  for (int i = -2; i < frames; ++i) {
    sim.reset(path.pose_at(path.length_m() * std::max(0, i) / std::max(1, frames)));
    cv::Mat picture;
    const double r = elapsed_ms([&] { picture = sim.render(); });
    const double d = elapsed_ms([&] { detector.detect(picture); });
    if (i >= 0) render_ms.push_back(r), detect_ms.push_back(d);
  }
  cv::setNumThreads(threads);
  return {median(detect_ms), median(render_ms)};
}

}  // namespace semvtr::experiment
