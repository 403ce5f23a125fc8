#include "semvtr/server/pipeline.hpp"

#include "detail/live_streams.hpp"
#include "detail/video_encoder.hpp"
#include "detail/wire_codec.hpp"

namespace semvtr::server {

// A control loop fault that repeats at once (e.g. a vehicle that keeps throwing) must not spin.
constexpr auto kFaultPause = std::chrono::milliseconds(20);

Pipeline::Pipeline(std::shared_ptr<Vehicle> vehicle, RouteStore& store, Hub& hub, PipelineConfig config,
                   FrameDetector detector)
    : MissionRunner(
          vehicle, store, config,
          // detector_stats() is asked only by steps, once the pipeline is whole
          std::make_unique<detail::LiveStreams>(hub, config, vehicle->camera(), [this] { return detector_stats(); })),
      vehicle_(std::move(vehicle)),
      detector_(std::move(detector)),
      video_(std::make_unique<detail::VideoEncoder>(
          hub, detail::VideoEncoder::Config{config.video_fps, config.jpeg_quality})) {}

Pipeline::~Pipeline() { stop(); }  // then the runner's destructor joins the route writers

void Pipeline::start() {
  if (running_.exchange(true)) return;
  video_->start();
  thread_ = std::thread([this] { run(); });
}

void Pipeline::stop() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
  video_->stop();
  finish_writes();
}

// The thread boundary: a fault in a tick stops the mission and hovers, and the loop carries on.
void Pipeline::run() {
  while (running_) {
    try {
      tick(vehicle_->next_frame(config().frame_timeout));
      continue;
    } catch (const std::exception& e) {
      on_fault(e.what());
    } catch (...) {
      on_fault("an exception that is not a std::exception");
    }
    std::this_thread::sleep_for(kFaultPause);
  }
}

void Pipeline::tick(std::optional<Frame> frame) {
  const auto start = Clock::now();
  if (!frame) {
    Frame idle;  // no frame: still enforce the deadman and start pending missions
    idle.telemetry = vehicle_->telemetry();
    step(idle, nullptr);
    return;
  }
  std::optional<std::vector<Detection>> detected;
  const std::vector<Detection>* detections = nullptr;
  if (frame->detections) {
    detections = &*frame->detections;
  } else if (detector_.detect && !frame->image.empty()) {
    detector_used_ = true;
    detected = detector_.detect(*frame);  // outside the runner's lock
    if (detected) detections = &*detected;
  }
  step(*frame, detections);
  video_->offer(frame->image, detections);
  record_tick(start);
}

void Pipeline::record_tick(Clock::time_point start) {
  std::lock_guard lock(stats_mutex_);
  constexpr std::size_t kKeep = 4096;
  const auto busy = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  if (last_tick_) {
    stats_.periods_ms.push_back(std::chrono::duration<double, std::milli>(start - *last_tick_).count());
    stats_.busy_ms.push_back(busy);
    if (stats_.periods_ms.size() > kKeep) {
      stats_.periods_ms.erase(stats_.periods_ms.begin());
      stats_.busy_ms.erase(stats_.busy_ms.begin());
    }
  }
  ++stats_.ticks;
  last_tick_ = start;
}

TickStats Pipeline::tick_stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

std::optional<DetectorStats> Pipeline::detector_stats() const {
  if (!detector_used_ || !detector_.stats) return std::nullopt;
  return detector_.stats();
}

nlohmann::json Pipeline::status() const { return detail::status_json(snapshot(), detector_stats()); }

}  // namespace semvtr::server
