#pragma once
// The mission pipeline: a MissionRunner driven by a control loop. One thread at the camera rate
// pulls frames from the vehicle, gets their detections (from the frame, else from the
// detector), steps the runner (mission, take-off, route writer, command) and offers the frame
// to the video encoder (MJPEG on its own thread); the runner's steps are published by the live
// streams. Orders from the API (teach, repeat, stop, sticks...) are the runner's thread-safe
// calls that only touch state under a short lock; the loop never waits on a network client.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "semvtr/drone/vehicle.hpp"
#include "semvtr/server/frame_detector.hpp"
#include "semvtr/server/hub.hpp"
#include "semvtr/server/mission_runner.hpp"
#include "semvtr/server/pipeline_config.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr::server {

namespace detail {
class VideoEncoder;
}

// Periods between consecutive frames processed, for tests and benchmarks.
struct TickStats {
  std::uint64_t ticks = 0;
  std::vector<double> periods_ms;  // the most recent periods, oldest first
  std::vector<double> busy_ms;     // the processing time of the same ticks
};

class Pipeline : public MissionRunner {
 public:
  Pipeline(std::shared_ptr<Vehicle> vehicle, RouteStore& store, Hub& hub, PipelineConfig config,
           FrameDetector detector = {});
  ~Pipeline() override;  // stop()

  void start();  // starts the control loop and the video encoder
  void stop();   // stops them (no flight action) and joins the route writers; idempotent

  // The body of GET /api/status.
  nlohmann::json status() const;
  TickStats tick_stats() const;

 private:
  void run();
  void tick(std::optional<Frame> frame);
  void record_tick(std::chrono::steady_clock::time_point start);
  std::optional<DetectorStats> detector_stats() const;  // none until the detector has had frames

  std::shared_ptr<Vehicle> vehicle_;
  FrameDetector detector_;
  std::atomic<bool> detector_used_{false};
  std::unique_ptr<detail::VideoEncoder> video_;

  mutable std::mutex stats_mutex_;
  TickStats stats_;
  std::optional<std::chrono::steady_clock::time_point> last_tick_;

  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace semvtr::server
