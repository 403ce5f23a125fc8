#pragma once
// What the mission reads at each simulation step: the world's detector model at its rate, or a
// real Detector reading rendered frames on the timing model of detector_schedule.hpp; either
// seen camera.latency_ms late (the first step at or after), as the Bebop's video arrives.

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

class DetectorFeed {
 public:
  // real == nullptr: the world's detector model, one frame per step of 1 / detector.rate_hz.
  DetectorFeed(const World& world, const DetectorInLoop* real);
  double step_s() const { return step_s_; }
  // Once per step, before the simulator steps: the detections reaching the mission now, if any.
  std::optional<std::vector<Detection>> next(Simulator& sim);
  int frames() const { return frames_; }           // frames the detector read
  long detections() const { return detections_; }  // objects it reported in them

 private:
  std::vector<Detection> read(Simulator& sim);
  std::optional<std::vector<Detection>> undelayed(Simulator& sim);

  const DetectorInLoop* real_;
  double step_s_;
  std::optional<DetectorSchedule> schedule_;
  long step_ = 0;
  std::deque<std::pair<long, std::vector<Detection>>> pending_;  // read step, its result
  long delay_steps_ = 0, delay_step_ = 0;                        // the camera's latency, in steps
  std::deque<std::pair<long, std::vector<Detection>>> delayed_;  // due step, the result
  int frames_ = 0;
  long detections_ = 0;
};

// The detector's time per frame on `frames` pictures rendered along the world's teach path
// (after two unmeasured frames), single-threaded: medians, milliseconds.
struct DetectorMeasurement {
  double detect_ms = 0, render_ms = 0;
};
DetectorMeasurement measure_detector(Detector& detector, const World& world, int frames = 20);

}  // namespace semvtr::experiment
