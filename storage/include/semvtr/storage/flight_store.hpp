#pragma once
// The flights of a data directory: one file per teach or repeat (format in flight.hpp).
//
//   DATA/flights/<id>.flight   id = start time and kind, "20261222-115500-123-repeat" (a "-2"
//                              suffix when taken): sorting ids sorts flights oldest first
//
// A size budget bounds the folder: starting a flight, and every MiB a flight grows, removes the
// oldest flights until the others fit, never one being recorded. A flight that alone outgrows
// the budget stops recording (its recorder reports it). The recorder holds an flock(2) on its
// file while recording, so any process sees that a flight is being recorded.
// Reading streams the file: a summary or a page of ticks never holds the whole flight.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "semvtr/storage/flight.hpp"
#include "semvtr/storage/flight_recorder.hpp"
#include "semvtr/storage/flight_timeline.hpp"
#include "semvtr/storage/store_error.hpp"

namespace semvtr {

namespace detail {
class FlightRecords;
class FlightSummaries;
class FlightTimelines;
}  // namespace detail

struct FlightStoreConfig {
  // 1 GiB: of repeats at ~16 ticks/s, ~38 hours of ticks, ~27 with 1 Hz JPEGs, ~17 with heatmaps too
  std::uint64_t budget_bytes = std::uint64_t(1) << 30;
  double image_hz = 1.0;        // camera JPEGs per second of flight
  int heatmap_every_ticks = 2;  // a repeat's heatmap after every this many ticks (0: none)
};

// Where a repeat relocalized or lost itself.
struct FlightEvent {
  std::int64_t tick = 0;
  double t_s = 0;
  std::optional<std::int32_t> keyframe;  // the repeat's keyframe at that tick
};

struct FlightSummary {
  std::string id;
  FlightHeader header;
  // The end record's; "recording" while recorded, "interrupted" without one (a crash),
  // "unreadable" for a file that is not a flight or lost its header (`reason` says why).
  std::string outcome;
  std::string reason;
  double duration_s = 0;  // from the first tick to the last
  std::int64_t ticks = 0, images = 0;
  std::uint64_t bytes = 0;  // of the file
  bool recording = false;
  std::vector<FlightEvent> relocalized, lost;
  std::vector<std::string> problems;  // damaged records skipped, a torn tail
};

// Reads one flight front to back. Throws StoreError: not_found, io, or corrupt (not a flight
// file, no whole header record, a route keyframe that does not decode).
class FlightReader {
 public:
  explicit FlightReader(const std::filesystem::path& file);
  ~FlightReader();
  FlightReader(FlightReader&&) noexcept;
  FlightReader& operator=(FlightReader&&) noexcept;

  const FlightHeader& header() const { return header_; }
  const Route& route() const { return route_; }  // a repeat's; empty for a teach
  // The next tick (images are counted and skipped), or nullopt after the last.
  std::optional<FlightTick> next_tick();
  std::int64_t images() const { return images_; }
  const std::vector<FlightImageRef>& image_refs() const { return image_refs_; }        // the images passed so far
  const std::vector<FlightHeatmapRef>& heatmap_refs() const { return heatmap_refs_; }  // the heatmaps passed so far
  const std::optional<FlightEnd>& end() const { return end_; }                         // known once next_tick ended
  const std::vector<std::string>& problems() const;

 private:
  std::unique_ptr<detail::FlightRecords> records_;
  FlightHeader header_;
  Route route_;
  std::optional<FlightTick> first_tick_;  // read while reading the route
  std::int64_t images_ = 0;
  std::vector<FlightImageRef> image_refs_;
  std::vector<FlightHeatmapRef> heatmap_refs_;
  std::optional<FlightEnd> end_;
};

class FlightStore {
 public:
  // Touches no file: start() creates DATA/flights when missing.
  FlightStore(const std::filesystem::path& data_dir, FlightStoreConfig config = {});

  // Starts recording a flight (pruning first); throws StoreError(io) when DATA/flights or the
  // file cannot be created. `route`: a repeat's, stored in the flight so that a replay needs nothing else.
  // An empty header.started_utc is set to now.
  std::unique_ptr<FlightRecorder> start(FlightHeader header, const Route* route = nullptr) const;
  // Oldest first, unreadable files too (outcome "unreadable"). Files that vanish or cannot be
  // read (io) meanwhile are left out, with a message in `problems` when given.
  std::vector<FlightSummary> list(std::vector<std::string>* problems = nullptr) const;
  // Throws bad_id, not_found, io. Reads the whole flight the first time, and again only once
  // the file has changed.
  FlightSummary summary(const std::string& id) const;
  // Ticks with index in [from, to), at most `limit`, in order.
  std::vector<FlightTick> ticks(const std::string& id, std::int64_t from, std::int64_t to, std::size_t limit) const;
  // The flight's timeline (flight_timeline.hpp), remembered like the summary. Throws bad_id,
  // not_found, io, corrupt (not a flight, no whole header).
  FlightTimeline timeline(const std::string& id) const;
  // The camera image recorded nearest t_s, nullopt when the flight has none. Throws as timeline().
  std::optional<FlightImage> image(const std::string& id, double t_s) const;
  // Throws not_found, or in_use for a flight being recorded.
  void remove(const std::string& id) const;
  // Removes the oldest flights not being recorded until the folder fits the budget (never
  // `keep`); returns their ids.
  std::vector<std::string> prune(const std::string& keep = {}) const;

  std::filesystem::path path(const std::string& id) const;  // validates the id
  const std::filesystem::path& dir() const { return dir_; }
  const FlightStoreConfig& config() const { return config_; }

 private:
  std::filesystem::path dir_;
  FlightStoreConfig config_;
  std::shared_ptr<detail::FlightSummaries> summaries_;  // shared by copies of this store
  std::shared_ptr<detail::FlightTimelines> timelines_;
};

}  // namespace semvtr
