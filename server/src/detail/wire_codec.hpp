#pragma once
// The wire codec: every JSON shape the server sends (REST bodies, stream messages, the route
// metadata it stores), as docs/api.md describes them. One place, so the two never drift apart.

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "semvtr/core/config.hpp"
#include "semvtr/core/detector_stats.hpp"
#include "semvtr/core/mission.hpp"
#include "semvtr/core/route_audit.hpp"
#include "semvtr/core/sequence_matcher.hpp"
#include "semvtr/core/types.hpp"
#include "semvtr/drone/vehicle.hpp"
#include "semvtr/drone/world.hpp"
#include "semvtr/server/mission_runner.hpp"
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
nlohmann::json experience_json(const ExperienceInfo& experience);
nlohmann::json keyframe_json(const Keyframe& keyframe, std::int64_t index);
// GET /api/world: the world file's JSON (to_json, drone/world.hpp) with each object's COCO class_id.
nlohmann::json world_json(const World& world);
// GET /api/routes/{id}: the manifest, its configuration, every keyframe and what was damaged.
nlohmann::json route_json(const LoadedRoute& loaded);
// GET /api/routes/{id}/audit: the audit (to_json of route_audit.hpp) with the route's id,
// "readable": true and what loading skipped; for a route whose files cannot be read, a report
// of one severe "unreadable" finding saying why.
nlohmann::json route_audit_json(const LoadedRoute& loaded, const RouteAudit& audit);
nlohmann::json unreadable_route_audit_json(const std::string& id, const std::string& why);
// {"error": {"code": code, "message": message}}: every REST refusal.
nlohmann::json error_json(std::string_view code, std::string_view message);

// A message for the stream: {"type": type, "t": now} followed by the fields of `body`.
nlohmann::json message(const char* type, nlohmann::json body = nlohmann::json::object());
// The stream's first message: who the client is, what the server and its drone are.
nlohmann::json hello_json(std::string_view role, const std::string& version, const std::string& drone, bool simulator,
                          const CameraSize& camera, std::chrono::milliseconds deadman);
// The answer to a ping, with its id.
nlohmann::json pong_json(const nlohmann::json& id);
// The stream's error message, serialised: {"type": "error", "t": ..., "code", "message"}.
std::string stream_error(std::string_view code, std::string_view message);

// GET /api/status and the state stream. `detector`: null unless the detector has had frames.
nlohmann::json status_json(const MissionSnapshot& snapshot, const std::optional<DetectorStats>& detector);
// The telemetry stream: the drone's telemetry and the detector's.
nlohmann::json telemetry_message_json(const Telemetry& telemetry, const std::optional<DetectorStats>& detector);
// The pose stream: the frame's pose and its camera time.
nlohmann::json pose_message_json(const Pose& pose, double frame_t);
// The log stream: one line of the operator's log ("info", "warn" or "error").
nlohmann::json log_json(const std::string& level, const std::string& message);
// The route library changed: how, and which route.
nlohmann::json routes_changed_json(std::string_view change, const std::string& route_id);
// The control stream: who decided the command, and the repeat's control terms when it did.
nlohmann::json control_json(std::string_view source, const VelocityCommand& command, const ControlOutput* control);
// The detections stream; each object says whether the scene filter keeps it.
nlohmann::json detections_json(double frame_t, const CameraSize& camera, const std::vector<Detection>& detections,
                               const FilterConfig& filter);
// The match stream: the current scene against the matched keyframe's, pair by pair.
nlohmann::json match_json(const RepeatStep& step, const Route& route, const std::string& route_id,
                          const SimilarityConfig& similarity);
// The heatmap stream: the matcher's window, values scaled to 0..255.
nlohmann::json heatmap_json(const HeatmapWindow& heatmap, const Route& route);
// The same for a route of `route_size` keyframes, best.experience given as its id or null.
nlohmann::json heatmap_json(const HeatmapWindow& heatmap, std::size_t route_size, const nlohmann::json& experience);
// What a taught route's manifest keeps: who flew it, why it ended, how long, blind stretches.
nlohmann::json teach_metadata_json(const Route& route, Pilot pilot, const std::string& why, const std::string& world,
                                   double length_m, const std::vector<BlindStretch>& blind);

}  // namespace semvtr::server::detail
