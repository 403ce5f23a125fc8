#pragma once
// What an asynchronous detector reports about itself (telemetry): plain data, so that the
// server can carry it without depending on the detector.

#include <cstdint>
#include <string>

namespace semvtr {

// Rates and mean latencies are exponentially smoothed over about the last 10 frames.
struct DetectorStats {
  double rate_hz = 0;           // detections completed per second
  double latency_ms = 0;        // submit to result, including the wait in the slot (mean)
  double last_latency_ms = 0;   // of the newest result
  std::uint64_t submitted = 0;  // frames handed to the detector
  std::uint64_t detected = 0;   // frames the detector ran on successfully
  std::uint64_t skipped = 0;    // frames replaced in the slot by a newer one
  std::uint64_t failed = 0;     // frames on which the detector threw
  std::string last_error;       // message of the last failure, empty if none
};

}  // namespace semvtr
