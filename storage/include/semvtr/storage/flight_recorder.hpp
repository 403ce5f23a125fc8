#pragma once
// Writes one flight (format in flight.hpp) as it happens. A failing disk never stops the mission:
// the first write that fails ends the recording, take_error() reports it once, and every later
// call does nothing. The recorder never throws from tick(), image() or finish().
// One thread: the mission's loop.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "semvtr/storage/flight.hpp"

namespace semvtr {

// Where the records go. append() writes all bytes or throws (StoreError(io) for a file) and then
// leaves the sink as it was before the call, so that a failed write tears no record.
class FlightSink {
 public:
  virtual ~FlightSink() = default;
  virtual void append(const std::vector<std::uint8_t>& bytes) = 0;
  virtual void sync() = 0;  // to stable storage (fdatasync for a file)
};

struct FlightRecorderConfig {
  double image_hz = 1.0;  // camera JPEGs per second of flight time (0: none)
  // A repeat's heatmap after every this many ticks (0: none): 2 measured 824 B a heatmap, 412 B
  // a tick beside the tick's own 505 B, in a simulated repeat (docs/api.md, Flights).
  int heatmap_every_ticks = 2;
  // Called, when set, after every record with the flight's size so far; returning false ends
  // the recording (take_error() says why): the store's size budget.
  std::function<bool(std::uint64_t bytes, std::string& why)> keep_going;
};

class FlightRecorder {
 public:
  // Writes the file header, `header` and, for a repeat, every keyframe of `route`. `id` names
  // the flight (FlightStore's), for the caller.
  FlightRecorder(std::unique_ptr<FlightSink> sink, const FlightHeader& header, const Route* route,
                 FlightRecorderConfig config = {}, std::string id = {});
  ~FlightRecorder();  // finish("interrupted", ...) when finish was not called
  FlightRecorder(const FlightRecorder&) = delete;
  FlightRecorder& operator=(const FlightRecorder&) = delete;

  void tick(double t_s, const std::vector<Detection>& detections, const VehicleState& vehicle,
            const Mission::Step& step) noexcept;
  // Whether a camera JPEG at t_s is due (image_hz): the caller encodes one only then.
  bool wants_image(double t_s) const noexcept;
  void image(double t_s, const std::vector<std::uint8_t>& jpeg) noexcept;
  // Whether the tick just recorded wants its heatmap (heatmap_every_ticks): the caller asks the
  // matcher for one only then.
  bool wants_heatmap() const noexcept;
  // The matcher's window after the tick just recorded, on a route of `route_size` keyframes.
  void heatmap(const HeatmapWindow& window, std::int32_t route_size) noexcept;
  // The mission's heatmap (at most `max_rows` rows) when the tick just recorded wants one and its
  // `step` was the repeater's, as the live stream sends it: what the server and experiments call.
  void heatmap_of(const Mission& mission, const Mission::Step& step, int max_rows) noexcept;
  // The end record, then a sync. Later calls do nothing.
  void finish(const std::string& outcome, const std::string& reason) noexcept;

  bool recording() const { return !failed_ && !finished_; }
  // Why the recording stopped early, once: "flight DATA/flights/x.flight: ...: No space left ...".
  std::optional<std::string> take_error();
  const std::string& id() const { return id_; }
  std::int64_t ticks() const { return ticks_; }
  std::uint64_t bytes() const { return bytes_; }

 private:
  bool write(const std::vector<std::uint8_t>& payload) noexcept;  // false: not written

  std::unique_ptr<FlightSink> sink_;
  FlightRecorderConfig config_;
  std::string id_;
  std::int64_t ticks_ = 0;
  double last_tick_s_ = 0;
  std::int64_t heatmap_tick_ = -1;  // the tick whose heatmap was recorded last
  std::uint64_t bytes_ = 0;
  std::optional<double> last_image_s_;
  bool failed_ = false, finished_ = false, reported_ = false;
  std::string error_;
};

}  // namespace semvtr
