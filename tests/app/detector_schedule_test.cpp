// The timing of a real detector in the simulation (experiment/detector_schedule.hpp): which steps
// read a frame and which deliver a result, computed by hand.

#include <catch2/catch.hpp>

#include <vector>

#include "experiment/detector_schedule.hpp"

using semvtr::experiment::DetectorSchedule;
using semvtr::experiment::DetectorTiming;

namespace {

struct Trace {
  std::vector<long> reads;
  std::vector<std::pair<long, long>> results;  // (delivering step, step read)
};

Trace run(DetectorTiming timing, double step_s, long steps) {
  DetectorSchedule schedule(timing, step_s);
  Trace t;
  for (long k = 0; k < steps; ++k) {
    const auto s = schedule.next();
    if (s.read) t.reads.push_back(k);
    if (s.result_of) t.results.emplace_back(k, *s.result_of);
  }
  return t;
}

}  // namespace

TEST_CASE("50 ms latency at 15 frames/s: every other 30 Hz step reads, its result two steps later",
          "[detector_schedule]") {
  // Read at 0 (free again at 66.7 ms = step 2), result at the first step at or after 50 ms: 2.
  const auto t = run({0.050, 1.0 / 15}, 1.0 / 30, 9);
  CHECK(t.reads == std::vector<long>{0, 2, 4, 6, 8});
  CHECK(t.results == std::vector<std::pair<long, long>>{{2, 0}, {4, 2}, {6, 4}, {8, 6}});
}

TEST_CASE("a 25 frames/s detector at 30 Hz steps takes the newest frame when it frees up", "[detector_schedule]") {
  // L = P = 40 ms: free at 40, 80, 120, 160 ms it reads the frames of 33.3, 66.7, 100, 133.3 ms
  // (steps 1-4) starting then; free at 200 ms it reads frame 6 at once, so frame 5 is skipped.
  // Results at the first step at or after start + 40 ms: 80 -> 3, 120 -> 4, 160 -> 5, 200 -> 6.
  const auto t = run({0.040, 0.040}, 1.0 / 30, 12);
  CHECK(t.reads == std::vector<long>{0, 1, 2, 3, 4, 6, 7, 8, 9, 10});
  CHECK(t.results ==
        std::vector<std::pair<long, long>>{{2, 0}, {3, 1}, {4, 2}, {5, 3}, {6, 4}, {8, 6}, {9, 7}, {10, 8}, {11, 9}});
}

TEST_CASE("over a long run the detector reads at its own rate", "[detector_schedule]") {
  const auto t = run({0.030, 0.045}, 1.0 / 30, 30 * 60);  // a minute
  CHECK(static_cast<double>(t.reads.size()) == Approx(60 / 0.045).margin(1));
  // A frame waits up to a step for the detector to free up, then 30 ms: its result comes one
  // or two steps after it, never sooner than the latency.
  for (const auto& [at, of] : t.results) {
    INFO("result of step " << of << " at step " << at);
    CHECK((at == of + 1 || at == of + 2));
  }
  CHECK(t.results[1] == std::pair<long, long>{3, 1});  // read at 45 ms, result due at 75 ms
}

TEST_CASE("a detector faster than the camera reads every frame", "[detector_schedule]") {
  const auto zero = run({0, 0}, 1.0 / 30, 5);  // no latency: each result at its own step
  CHECK(zero.reads == std::vector<long>{0, 1, 2, 3, 4});
  CHECK(zero.results == std::vector<std::pair<long, long>>{{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}});
  const auto fast = run({0.010, 0.010}, 1.0 / 30, 3);  // 10 ms: the next step
  CHECK(fast.reads == std::vector<long>{0, 1, 2});
  CHECK(fast.results == std::vector<std::pair<long, long>>{{1, 0}, {2, 1}});
}

TEST_CASE("a period shorter than the latency is refused", "[detector_schedule]") {
  CHECK_THROWS_AS(DetectorSchedule({0.050, 0.040}, 1.0 / 30), std::invalid_argument);
  CHECK_THROWS_AS(DetectorSchedule({0.050, 0.050}, 0), std::invalid_argument);
}

TEST_CASE("a measured latency whose rate rounds its period one ulp under it is taken as period = latency",
          "[detector_schedule]") {
  // 6.6 ms: 1 / (1000 / 6.6) s is one rounding below 0.0066 s, as the experiment derives it.
  const double latency_s = 6.6 / 1000.0;
  const double period_s = 1.0 / (1000.0 / 6.6);
  REQUIRE(period_s < latency_s);
  const auto t = run({latency_s, period_s}, 1.0 / 30, 3);
  CHECK(t.reads == std::vector<long>{0, 1, 2});
  CHECK(t.results == std::vector<std::pair<long, long>>{{1, 0}, {2, 1}});
}
