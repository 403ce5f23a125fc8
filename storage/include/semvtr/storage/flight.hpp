#pragma once
// A flight: one teach or repeat as its Mission saw it, recorded so that it can be replayed.
//
//   DATA/flights/<id>.flight   a 16-byte file header (magic "SVTRFL01", u32 version 1, u32 0),
//                              then records as in keyframes.bin: u32 payload length, u32 CRC32
//                              of the payload, payload. Payload byte 0 is its type:
//     header    once, first: JSON (FlightHeader)
//     keyframe  a repeat's route, one record per keyframe, before the first tick (exact values)
//     tick      per Mission::observe: t_s, detections, VehicleState, and the Step it returned
//     image     a low-rate JPEG of the camera: t_s, the JPEG bytes
//     heatmap   a repeat's matcher window after every Nth tick (FlightHeatmap): the tick's index
//               and t_s, the window's shape, best line and prior, its cells as bytes 0..255 with
//               runs of zeros coded as 0, count (flights recorded before it have none)
//     end       once, last: JSON {"outcome", "reason", "ended_utc"}
// Numbers are stored bit for bit (f64, f32), so a replay can compare every decision exactly.
// A torn tail loses the record being written; a record that fails its CRC is skipped (its
// length still holds) or, when its length is impossible, ends the flight there.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "semvtr/core/mission.hpp"
#include "semvtr/core/sequence_matcher.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr {

enum class FlightKind { teach, repeat };
std::string_view to_string(FlightKind kind);

struct FlightHeader {
  FlightKind kind = FlightKind::repeat;
  std::string route_id;    // the route taught or repeated; may be empty (an experiment's trial)
  std::string route_name;  // teach: the name Mission::start_teach was given
  nlohmann::json config = nlohmann::json::object();  // to_json(Config) the mission ran with
  CameraSize camera;
  std::string started_utc;                             // ISO 8601, UTC, milliseconds
  std::string software_version;                        // of the recording program
  nlohmann::json metadata = nlohmann::json::object();  // free: world, trial seed, ...
};

// One call of Mission::observe: what went in and what came out. The step's repeat->scene (the
// filtered detections, derived from the inputs) is not recorded and reads back empty.
struct FlightTick {
  std::int64_t index = 0;  // 0, 1, ... as recorded
  double t_s = 0;
  std::vector<Detection> detections;
  VehicleState vehicle;
  Mission::Step step;
};

// The heatmap as the console showed it live after tick `tick`: the matcher's window, its cells
// rounded to steps of 1/255 (what the live stream sends), the best line and prior exact.
struct FlightHeatmap {
  std::int64_t tick = 0;
  double t_s = 0;
  std::int32_t route_size = 0;  // keyframes of the route repeated
  HeatmapWindow window;         // window.best->experience is not kept (-1)
};

struct FlightEnd {
  std::string outcome;  // "finished", "aborted", "stopped", "cancelled", ...
  std::string reason;
  std::string ended_utc;
};

// The decisions of a step as named values, rendered exactly ("%.17g" for numbers): the fields a
// replay compares, in a fixed order, e.g. {"state", "repeating"}, {"command.forward", "0.25"}.
std::vector<std::pair<std::string, std::string>> decision_fields(const Mission::Step& step);

nlohmann::json to_json(const FlightHeader& header);
// Throws StoreError(corrupt) naming the missing or mistyped key.
FlightHeader flight_header_from_json(const nlohmann::json& json);
// A tick for the REST API: inputs, state, command, match, keyframe, event, explanation.
nlohmann::json to_json(const FlightTick& tick);

}  // namespace semvtr
