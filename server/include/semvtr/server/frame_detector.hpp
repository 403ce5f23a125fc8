#pragma once
// The detector for frames that come without detections (a real camera; simulated frames come
// with theirs), as the pipeline sees it.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "semvtr/core/detector_stats.hpp"
#include "semvtr/core/types.hpp"
#include "semvtr/drone/vehicle.hpp"

namespace semvtr::server {

struct FrameDetector {
  // Called on the pipeline thread for each such frame; empty when there are none yet (e.g. an
  // asynchronous detector still busy).
  std::function<std::optional<std::vector<Detection>>(const Frame& frame)> detect;
  // Its rate, latency and frame counts, for telemetry ("detector" in docs/api.md); optional.
  std::function<DetectorStats()> stats;
};

// An asynchronous detector (semvtr::AsyncDetector: submit(), latest(), stats()) as a
// FrameDetector: each frame is submitted (a copy of its pixels) and gets the newest result not
// yet used, so the control loop never waits for the CNN. A template so that the server does
// not depend on the detector library.
template <class Async> FrameDetector latest_result_detector(std::shared_ptr<Async> detector) {
  auto last = std::make_shared<std::uint64_t>(0);
  auto next_id = std::make_shared<std::uint64_t>(1);
  auto detect = [detector, last, next_id](const Frame& frame) -> std::optional<std::vector<Detection>> {
    detector->submit(frame.image.clone(), (*next_id)++, frame.timestamp_s);
    auto result = detector->latest();
    if (!result || result->frame_id == *last) return std::nullopt;
    *last = result->frame_id;
    return std::move(result->detections);
  };
  return {std::move(detect), [detector] { return detector->stats(); }};
}

}  // namespace semvtr::server
