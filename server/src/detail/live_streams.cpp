#include "detail/live_streams.hpp"

#include <iostream>

#include "detail/wire_codec.hpp"

namespace semvtr::server::detail {

using nlohmann::json;

LiveStreams::LiveStreams(Hub& hub, const PipelineConfig& config, CameraSize camera,
                         std::function<std::optional<DetectorStats>()> detector)
    : hub_(hub), camera_(camera), heatmap_max_rows_(config.heatmap_max_rows), detector_(std::move(detector)) {
  state_.hz = config.state_hz;
  telemetry_.hz = config.telemetry_hz;
  pose_.hz = config.pose_hz;
  control_.hz = config.control_hz;
  vision_.hz = config.vision_hz;
}

void LiveStreams::on_log(const std::string& level, const std::string& message) {
  std::clog << "semvtr serve: " << level << ": " << message << "\n";
  publish(Channel::log, "log", log_json(level, message));
}

// On the log's channel: in order, and never replaced by a newer one.
void LiveStreams::on_routes_changed(std::string_view change, const std::string& route_id) {
  publish(Channel::log, "routes_changed", routes_changed_json(change, route_id));
}

void LiveStreams::on_step(const StepView& v) {
  const auto now = RateGate::Clock::now();
  if (state_.due(now) || v.state_changed) publish(Channel::state, "state", status_json(v.snapshot(), detector_()));
  if (telemetry_.due(now))
    publish(Channel::telemetry, "telemetry", telemetry_message_json(v.frame.telemetry, detector_()));
  if (v.frame.T_world_body && pose_.due(now))
    publish(Channel::pose, "pose", pose_message_json(*v.frame.T_world_body, v.frame.timestamp_s));
  if (control_.due(now)) publish(Channel::control, "control", control_json(to_string(v.source), v.command, v.control));
  if (v.detections && vision_.due(now)) publish_vision(v);
}

void LiveStreams::publish_vision(const StepView& v) {
  publish(Channel::detections, "detections",
          detections_json(v.frame.timestamp_s, camera_, *v.detections, v.mission.config().filter));
  const Repeater* repeater = v.mission.repeater();
  if (!v.step || !v.step->repeat || !repeater || !v.route) return;
  json match = match_json(*v.step->repeat, repeater->route(), v.route->id, v.mission.config().similarity);
  match["frame_t"] = v.frame.timestamp_s;
  publish(Channel::match, "match", match);
  publish(Channel::heatmap, "heatmap", heatmap_json(repeater->matcher().heatmap(heatmap_max_rows_), repeater->route()));
}

void LiveStreams::publish(Channel channel, const char* type, const json& body) {
  hub_.publish(channel, dump(message(type, body)));
}

}  // namespace semvtr::server::detail
