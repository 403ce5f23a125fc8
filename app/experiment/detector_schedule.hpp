#pragma once
// When a real detector reads frames and when its results reach the mission, in simulated time.
//
// The model is the product's AsyncDetector (one frame in flight, newest frame wins): the
// simulation steps at the camera's rate, a frame per step. The detector, once free, reads the
// newest frame captured by then that it has not read, or waits for the next one; its result
// reaches the mission at the first step at or after (start of reading + latency); it is free
// again at (start of reading + period). A step with no result leaves the mission unobserved.
// Deterministic: only the two timing parameters and the step decide the schedule.

#include <deque>
#include <optional>

namespace semvtr::experiment {

struct DetectorTiming {
  double latency_s = 0;  // from reading a frame to its result
  double period_s = 0;   // between the starts of two readings when busy, >= latency_s
};

class DetectorSchedule {
 public:
  // step_s: the simulation step (1 / camera fps), > 0.
  DetectorSchedule(DetectorTiming timing, double step_s);

  struct Step {
    bool read = false;              // this step's frame is read by the detector
    std::optional<long> result_of;  // the step whose frame's result reaches the mission now
  };
  // Steps 0, 1, 2, ... in order, one call each.
  Step next();

 private:
  struct InFlight {
    long read_step, due_step;
  };
  DetectorTiming timing_;
  double step_s_;
  long step_ = 0;
  long last_read_ = -1;
  double free_s_ = 0;  // when the detector can start reading again
  std::deque<InFlight> in_flight_;
};

}  // namespace semvtr::experiment
