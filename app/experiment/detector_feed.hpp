#pragma once
// What the mission reads at each simulation step: the world's detector model at its rate, or a
// real Detector reading rendered frames on the timing model of detector_schedule.hpp; either
// seen camera.latency_ms late (the first step at or after), as the Bebop's video arrives.

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>
#include <utility>
#include <vector>

#include "experiment/detector_schedule.hpp"
#include "semvtr/detector/detector.hpp"
#include "semvtr/drone/simulator.hpp"

namespace semvtr::experiment {

// A real detector for one thread (a Detector is not thread-safe) and its timing.
struct DetectorInLoop {
  Detector& detector;
  DetectorTiming timing;
};

// Which steps' frames are read and when each reading reaches the mission: every step for the
// world's model (timing null), else the schedule of detector_schedule.hpp; then the camera's
// latency. T is what a reading yields: its detections, or a ticket for them read elsewhere.
template <class T> class FrameTimeline {
 public:
  FrameTimeline(const World& world, const DetectorTiming* timing);
  double step_s() const { return step_s_; }
  // Once per step: calls read() (-> T) if this step's frame is read; what reaches the mission now.
  template <class Read> std::optional<T> next(Read&& read);

 private:
  template <class Read> std::optional<T> undelayed(Read&& read);

  double step_s_;
  std::optional<DetectorSchedule> schedule_;
  long step_ = 0;
  std::deque<std::pair<long, T>> pending_;  // read step, its reading
  long delay_steps_ = 0, delay_step_ = 0;   // the camera's latency, in steps
  std::deque<std::pair<long, T>> delayed_;  // due step, the reading
};

class DetectorFeed {
 public:
  // real == nullptr: the world's detector model, one frame per step of 1 / detector.rate_hz.
  DetectorFeed(const World& world, const DetectorInLoop* real);
  double step_s() const { return timeline_.step_s(); }
  // Once per step, before the simulator steps: the detections reaching the mission now, if any.
  std::optional<std::vector<Detection>> next(Simulator& sim);
  int frames() const { return frames_; }           // frames the detector read
  long detections() const { return detections_; }  // objects it reported in them

 private:
  std::vector<Detection> read(Simulator& sim);

  const DetectorInLoop* real_;
  FrameTimeline<std::vector<Detection>> timeline_;
  int frames_ = 0;
  long detections_ = 0;
};

// The detector's time per frame on `frames` pictures rendered along the world's teach path
// (after two unmeasured frames), single-threaded: medians, milliseconds.
struct DetectorMeasurement {
  double detect_ms = 0, render_ms = 0;
};
DetectorMeasurement measure_detector(Detector& detector, const World& world, int frames = 20);

// The modelled detector keeps its own rate as the step (every existing figure); a real one steps
// at the camera's rate so that its latency is resolved finer than its period.
inline double feed_step_s(const World& world, bool real) {
  return 1.0 / std::max(1.0, real ? world.camera.fps : world.detector.rate_hz);
}

template <class T>
FrameTimeline<T>::FrameTimeline(const World& world, const DetectorTiming* timing)
    : step_s_(feed_step_s(world, timing != nullptr)),
      delay_steps_(static_cast<long>(std::ceil(world.camera.latency_ms / 1000.0 / step_s_ - 1e-9))) {
  if (timing) schedule_.emplace(*timing, step_s_);
}

template <class T> template <class Read> std::optional<T> FrameTimeline<T>::next(Read&& read) {
  auto result = undelayed(read);
  if (delay_steps_ <= 0) return result;
  const long k = delay_step_++;
  if (result) delayed_.emplace_back(k + delay_steps_, std::move(*result));
  if (delayed_.empty() || delayed_.front().first > k) return std::nullopt;
  auto out = std::move(delayed_.front().second);
  delayed_.pop_front();
  return out;
}

template <class T> template <class Read> std::optional<T> FrameTimeline<T>::undelayed(Read&& read) {
  if (!schedule_) return read();
  const long k = step_++;
  const DetectorSchedule::Step s = schedule_->next();
  if (s.read) pending_.emplace_back(k, read());
  if (!s.result_of) return std::nullopt;
  while (pending_.front().first != *s.result_of) pending_.pop_front();  // superseded readings
  auto out = std::move(pending_.front().second);
  pending_.pop_front();
  return out;
}

}  // namespace semvtr::experiment
