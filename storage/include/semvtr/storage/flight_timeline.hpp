#pragma once
// A flight at a glance, for the console's timeline and scrubber: its state bands, a downsampled
// trace of the match and the trail, where its camera images are, and a repeat's route path.
// Read from the whole flight once (FlightStore::timeline remembers it like the summary).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "semvtr/core/types.hpp"
#include "semvtr/storage/flight.hpp"

namespace semvtr {

// A run of ticks [from_tick, to_tick] in one state: the mission's state, except that a repeat's
// "repeating" tick whose matcher is not localized is "lost".
struct FlightBand {
  std::string state;
  std::int64_t from_tick = 0, to_tick = 0;
  double from_s = 0, to_s = 0;  // the first and last tick's t_s
};

struct FlightSample {
  std::int64_t tick = 0;
  double t_s = 0;
  std::optional<std::int32_t> keyframe;  // a repeat's current keyframe
  std::optional<double> score;           // its latest match's line score, 0..1
  bool localized = false;
  std::optional<Pose> pose;  // the vehicle's tracked pose, when something tracked it
};

// Where one camera JPEG is in the flight's file.
struct FlightImageRef {
  double t_s = 0;
  std::uint64_t offset = 0;  // of its record's length field
};

// Where one heatmap (flight.hpp) is in the flight's file.
struct FlightHeatmapRef {
  std::int64_t tick = 0;
  double t_s = 0;
  std::uint64_t offset = 0;  // of its record's length field
};

struct FlightImage {
  double t_s = 0;
  std::vector<std::uint8_t> jpeg;
};

struct FlightTimeline {
  std::int64_t ticks = 0;
  double first_s = 0, last_s = 0;  // the first and last tick's t_s (0 without ticks)
  std::vector<FlightBand> bands;
  std::vector<FlightSample> samples;            // evenly spread over the ticks, the first and last among them
  std::vector<FlightImageRef> images;           // in time order
  std::vector<FlightHeatmapRef> heatmaps;       // in time order; none in a flight recorded without
  std::vector<std::optional<Pose>> route_path;  // a repeat's keyframes, where taught
  std::vector<std::string> problems;
};

// Reads `file` whole. At most `max_samples` (>= 2) samples. Throws StoreError: not_found, io,
// corrupt (as FlightReader).
FlightTimeline read_flight_timeline(const std::filesystem::path& file, std::size_t max_samples = 2000);

// The image nearest t_s (the earlier on a tie), or nullptr when there is none.
const FlightImageRef* nearest_image(const FlightTimeline& timeline, double t_s);

// The heatmap as it was at t_s: the last one recorded at or before it (nullptr when none was yet).
const FlightHeatmapRef* heatmap_at(const FlightTimeline& timeline, double t_s);

// The heatmap at `ref` in `file`. Throws as read_flight_image.
FlightHeatmap read_flight_heatmap(const std::filesystem::path& file, const FlightHeatmapRef& ref);

// The image at `ref` in `file`. Throws StoreError: not_found, io, corrupt (the record there no
// longer verifies, e.g. the file was replaced).
FlightImage read_flight_image(const std::filesystem::path& file, const FlightImageRef& ref);

}  // namespace semvtr
