#pragma once
// What the mission runner reports of itself, as plain values: the body of GET /api/status and
// of the state stream before the wire codec renders it (docs/api.md).

#include <cstdint>
#include <optional>
#include <string>

#include "semvtr/core/mission.hpp"
#include "semvtr/drone/vehicle.hpp"
#include "semvtr/server/pipeline.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr::server::detail {

struct MissionSnapshot {
  MissionState state = MissionState::idle;
  std::string reason;                   // why it finished or aborted; empty otherwise
  Pilot pilot = Pilot::none;            // of the teach flying or starting
  std::optional<std::string> starting;  // "teach" or "repeat" until the mission is under way
  std::optional<RouteManifest> route;   // being taught or repeated, or the last one
  std::int64_t keyframes_queued = 0;    // of the route being taught, waiting for the disk
  std::optional<double> elapsed_s;      // since take-off, while active
  // Of the repeat (also once finished): the keyframe it is at, the last match's score, progress.
  std::optional<std::int32_t> keyframe;
  bool localized = false;
  std::optional<double> score, progress;

  Telemetry telemetry;
  std::optional<Pose> pose;  // of the last frame, when known
  std::string description;   // the drone's
  bool simulator = false;
  CameraSize camera;
};

}  // namespace semvtr::server::detail
