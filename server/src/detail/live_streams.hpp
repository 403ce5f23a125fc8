#pragma once
// The live streams of docs/api.md: after each step of the mission runner, the state, telemetry,
// pose, control, detections, match and heatmap messages, each at most at its rate, and the
// operator's log and the route library's changes (routes_changed), published to the hub. Every message is serialised
// once, invalid UTF-8 replaced; a slow client costs nothing here (the hub's queues are bounded, latest-wins).

#include <functional>
#include <optional>

#include <nlohmann/json.hpp>

#include "detail/rate_gate.hpp"
#include "semvtr/core/detector_stats.hpp"
#include "semvtr/server/hub.hpp"
#include "semvtr/server/mission_runner.hpp"
#include "semvtr/server/pipeline_config.hpp"

namespace semvtr::server::detail {

class LiveStreams : public MissionObserver {
 public:
  // `detector`: the detector's statistics, none until it has been given frames.
  LiveStreams(Hub& hub, const PipelineConfig& config, CameraSize camera,
              std::function<std::optional<DetectorStats>()> detector);

  void on_log(const std::string& level, const std::string& message) override;
  void on_step(const StepView& view) override;
  void on_routes_changed(std::string_view change, const std::string& route_id) override;

 private:
  void publish_vision(const StepView& view);  // detections, and the repeat's match and heatmap
  void publish(Channel channel, const char* type, const nlohmann::json& body);

  Hub& hub_;
  const CameraSize camera_;
  const int heatmap_max_rows_;
  std::function<std::optional<DetectorStats>()> detector_;
  RateGate state_, telemetry_, pose_, control_, vision_;  // only the control loop's thread uses them
};

}  // namespace semvtr::server::detail
