// The mission runner's flight recording: every teach and repeat to DATA/flights/, for replay
// and for the flights API. The disk work is one append per tick (no sync until the end); a
// failing disk stops the recording, is told to the operator once, and the mission flies on.

#include "detail/jpeg.hpp"
#include "detail/mission_runner_parts.hpp"
#include "semvtr/server/mission_runner.hpp"

namespace semvtr::server {

std::optional<std::string> MissionRunner::recording_flight() const {
  std::lock_guard lock(mutex_);
  if (!flight_ || !flight_->recording()) return std::nullopt;
  return flight_->id();
}

void MissionRunner::start_flight_locked(FlightKind kind, const Config& config, const Pending& pending) {
  if (!config_.record_flights) return;
  FlightHeader header;
  header.kind = kind;
  header.route_id = route_ ? route_->id : "";
  header.route_name = pending.name;
  header.config = to_json(config);
  header.camera = camera_;
  header.software_version = SEMVTR_VERSION;
  header.metadata = {{"vehicle", description_}};
  if (!config_.world_name.empty()) header.metadata["world"] = config_.world_name;
  try {
    flight_ = flights_.start(header, pending.route.get());
  } catch (const StoreError& e) {
    log("warn", std::string("this ") + std::string(to_string(kind)) + " is not recorded: " + e.what());
  }
}

void MissionRunner::record_tick_locked(const Frame& frame, const std::vector<Detection>& detections,
                                       const VehicleState& vehicle, const Mission::Step& step) {
  if (!flight_) return;
  flight_->tick(frame.timestamp_s, detections, vehicle, step);
  flight_->heatmap_of(mission_, step, config_.heatmap_max_rows);
  if (flight_->wants_image(frame.timestamp_s) && !frame.image.empty())
    flight_->image(frame.timestamp_s,
                   detail::thumbnail_jpeg(frame.image, config_.flight_image_width_px, config_.flight_image_quality));
  if (const auto error = flight_->take_error())
    log("warn", "flight recording stopped (the mission goes on): " + *error);
}

void MissionRunner::end_flight_locked() {
  if (!flight_ || detail::is_active(mission_.state())) return;
  const MissionState state = mission_.state();
  flight_->finish(state == MissionState::idle ? "taught" : std::string(to_string(state)), mission_.reason());
  if (const auto error = flight_->take_error()) log("warn", "flight recording stopped: " + *error);
  flight_.reset();
}

}  // namespace semvtr::server
