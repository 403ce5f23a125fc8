#pragma once
// semvtr values as the JSON of docs/api.md.

#include <optional>

#include <nlohmann/json.hpp>

#include "semvtr/core/detector_stats.hpp"
#include "semvtr/core/types.hpp"
#include "semvtr/drone/vehicle.hpp"
#include "semvtr/drone/world.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr::server::detail {

// Serialises `json` with invalid UTF-8 replaced by U+FFFD: request targets and headers are
// bytes from the network, and a plain dump() throws on them. Every JSON the server sends or
// logs goes through here.
std::string dump(const nlohmann::json& json, int indent = -1);

double unix_now();  // seconds since the epoch, wall clock
std::string utc_now_iso8601();

nlohmann::json box_json(const Box& box);
nlohmann::json object_json(const Detection& detection);
nlohmann::json objects_json(const std::vector<Detection>& objects);
nlohmann::json pose_json(const std::optional<Pose>& pose);
nlohmann::json command_json(const VelocityCommand& command);
nlohmann::json camera_json(const CameraSize& camera);
nlohmann::json telemetry_json(const Telemetry& telemetry);
nlohmann::json detector_stats_json(const DetectorStats& stats);
nlohmann::json manifest_json(const RouteManifest& manifest);
nlohmann::json keyframe_json(const Keyframe& keyframe, std::int64_t index);
nlohmann::json world_json(const World& world);
// A message for the stream: {"type": type, "t": now} followed by the fields of `body`.
nlohmann::json message(const char* type, nlohmann::json body = nlohmann::json::object());

}  // namespace semvtr::server::detail
