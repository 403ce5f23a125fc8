#include "experiment/detector_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace semvtr::experiment {
namespace {

// Step times are products of a step count and a step, so an exact multiple may land a rounding
// error either side of it: this much of a step counts as on it.
constexpr double kOnStep = 1e-6;
// A period given as 1 / (1000 / latency_ms) may come out one rounding under the latency.
constexpr double kSameTimeS = 1e-12;

}  // namespace

DetectorSchedule::DetectorSchedule(DetectorTiming timing, double step_s) : timing_(timing), step_s_(step_s) {
  if (!(step_s > 0)) throw std::invalid_argument("the simulation step must be positive");
  if (!(timing.latency_s >= 0) || timing.period_s < timing.latency_s - kSameTimeS)
    throw std::invalid_argument("the detector's period must be at least its latency (and the latency >= 0)");
  timing_.period_s = std::max(timing.period_s, timing.latency_s);
}

DetectorSchedule::Step DetectorSchedule::next() {
  const long k = step_++;
  Step out;
  const long newest_by_free = static_cast<long>(std::floor(free_s_ / step_s_ + kOnStep));
  if (k == std::max(last_read_ + 1, newest_by_free)) {
    const double start_s = std::max(free_s_, static_cast<double>(k) * step_s_);
    const long due = static_cast<long>(std::ceil((start_s + timing_.latency_s) / step_s_ - kOnStep));
    in_flight_.push_back({k, std::max(k, due)});
    last_read_ = k;
    free_s_ = start_s + timing_.period_s;
    out.read = true;
  }
  // Results due now; the newest wins, as the product gives the mission the newest result.
  while (!in_flight_.empty() && in_flight_.front().due_step <= k) {
    out.result_of = in_flight_.front().read_step;
    in_flight_.pop_front();
  }
  return out;
}

}  // namespace semvtr::experiment
