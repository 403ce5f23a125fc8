#include "experiment/detector_feed.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/core/utility.hpp>

#include "experiment/stats.hpp"
#include "semvtr/drone/teach_path.hpp"

namespace semvtr::experiment {
namespace {

template <class F> double elapsed_ms(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

DetectorFeed::DetectorFeed(const World& world, const DetectorInLoop* real)
    : real_(real), timeline_(world, real ? &real->timing : nullptr) {}

std::vector<Detection> DetectorFeed::read(Simulator& sim) {
  auto detections = real_ ? real_->detector.detect(sim.render()) : sim.detect();
  ++frames_;
  detections_ += static_cast<long>(detections.size());
  return detections;
}

std::optional<std::vector<Detection>> DetectorFeed::next(Simulator& sim) {
  return timeline_.next([&] { return read(sim); });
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
