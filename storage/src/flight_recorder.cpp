#include "semvtr/storage/flight_recorder.hpp"

#include <exception>
#include <stdexcept>

#include "detail/flight_codec.hpp"
#include "detail/route_layout.hpp"

namespace semvtr {

using detail::framed;

FlightRecorder::FlightRecorder(std::unique_ptr<FlightSink> sink, const FlightHeader& header, const Route* route,
                               FlightRecorderConfig config, std::string id)
    : sink_(std::move(sink)), config_(std::move(config)), id_(std::move(id)) {
  try {
    std::vector<std::uint8_t> start = detail::flight_file_header();
    const std::vector<std::uint8_t> head = framed(detail::encode_header(header));
    start.insert(start.end(), head.begin(), head.end());
    sink_->append(start);
    bytes_ = start.size();
  } catch (const std::exception& e) {
    failed_ = true;
    error_ = e.what();
  }
  if (route && header.kind == FlightKind::repeat)
    for (const Keyframe& k : route->keyframes) write(detail::encode_route_keyframe(k));
}

FlightRecorder::~FlightRecorder() { finish("interrupted", "the recording ended without an outcome"); }

void FlightRecorder::tick(double t_s, const std::vector<Detection>& detections, const VehicleState& vehicle,
                          const Mission::Step& step) noexcept {
  if (!recording()) return;
  try {
    FlightTick t{ticks_, t_s, detections, vehicle, step};
    if (t.step.repeat) t.step.repeat->scene = {};  // derived from the inputs: not recorded
    if (!write(detail::encode_tick(t))) return;
    ++ticks_;
    last_tick_s_ = t_s;
  } catch (const std::exception& e) {  // only bad_alloc can reach here: the recording stops
    failed_ = true;
    error_ = e.what();
  }
}

bool FlightRecorder::wants_image(double t_s) const noexcept {
  return recording() && config_.image_hz > 0 && (!last_image_s_ || t_s - *last_image_s_ >= 1.0 / config_.image_hz);
}

void FlightRecorder::image(double t_s, const std::vector<std::uint8_t>& jpeg) noexcept {
  if (!recording()) return;
  last_image_s_ = t_s;
  try {
    write(detail::encode_image(t_s, jpeg));
  } catch (const std::exception& e) {
    failed_ = true;
    error_ = e.what();
  }
}

bool FlightRecorder::wants_heatmap() const noexcept {
  const int every = config_.heatmap_every_ticks;
  return recording() && every > 0 && ticks_ > 0 && heatmap_tick_ != ticks_ - 1 && (ticks_ - 1) % every == 0;
}

void FlightRecorder::heatmap(const HeatmapWindow& window, std::int32_t route_size) noexcept {
  if (!recording() || ticks_ == 0 || heatmap_tick_ == ticks_ - 1) return;
  heatmap_tick_ = ticks_ - 1;
  try {
    write(detail::encode_heatmap({heatmap_tick_, last_tick_s_, route_size, window}));
  } catch (const std::invalid_argument&) {  // a window too large to record: only it is left out
  } catch (const std::exception& e) {       // only bad_alloc can reach here: the recording stops
    failed_ = true;
    error_ = e.what();
  }
}

void FlightRecorder::heatmap_of(const Mission& mission, const Mission::Step& step, int max_rows) noexcept {
  const Repeater* repeater = mission.repeater();
  if (!repeater || !step.repeat || !wants_heatmap()) return;
  try {
    heatmap(repeater->matcher().heatmap(max_rows), static_cast<std::int32_t>(repeater->route().size()));
  } catch (const std::exception& e) {  // only bad_alloc can reach here: the recording stops
    failed_ = true;
    error_ = e.what();
  }
}

void FlightRecorder::finish(const std::string& outcome, const std::string& reason) noexcept {
  if (!recording()) return;
  try {
    write(detail::encode_end({outcome, reason, detail::now_utc_iso()}));
    if (!failed_) sink_->sync();
  } catch (const std::exception& e) {
    failed_ = true;
    error_ = e.what();
  }
  finished_ = true;
}

std::optional<std::string> FlightRecorder::take_error() {
  if (!failed_ || reported_) return std::nullopt;
  reported_ = true;
  return error_;
}

bool FlightRecorder::write(const std::vector<std::uint8_t>& payload) noexcept {
  if (!recording()) return false;
  try {
    const std::vector<std::uint8_t> record = framed(payload);
    sink_->append(record);
    bytes_ += record.size();
  } catch (const std::exception& e) {
    failed_ = true;
    error_ = e.what();
    return false;
  }
  try {
    std::string why;
    if (config_.keep_going && !config_.keep_going(bytes_, why)) failed_ = true, error_ = why;
  } catch (const std::exception& e) {
    failed_ = true;
    error_ = std::string("the flights' budget could not be kept: ") + e.what();
  }
  return true;
}

}  // namespace semvtr
