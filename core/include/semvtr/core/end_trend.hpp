#pragma once
// Where the route's end is by the trend of its objects' size over the path flown. Through a
// pinhole an object's apparent size goes as one over its distance, so while the drone closes on
// the end the inverse of the size ratio (taught / seen) falls on a straight line against the
// metres flown, and reaches 1 where the end was taught. A line fitted to the recent readings,
// with the one reading farthest from it left out when it disagrees, tells the odometer reading
// of the end; the end is reached when the path flown reaches it, even if the views have gone
// blind in between (an object leaving the image as the drone comes close).

#include <optional>
#include <vector>

namespace semvtr {

struct EndTrendConfig {
  bool enabled = true;            // off: the end's size is counted frame by frame only (MissionConfig)
  int min_points = 4;             // readings a line needs (after one is left out)
  int max_points = 12;            // the most recent readings kept
  double min_ratio = 0.5;         // readings of a smaller size ratio (objects twice as far) are ignored
  double max_residual = 0.1;      // the reading farthest from the line, if this far (in 1/ratio), is left out
  double min_span_m = 0.3;        // metres flown between the first and last readings of a line
  double min_slope_per_m = 0.05;  // 1/ratio must fall at least this much per metre (approaching)
  double max_ahead_m = 2.0;       // an end predicted farther than this past the last reading is not trusted
};

// One reading: the odometer (metres flown, turns not counted) and the size ratio seen / taught.
struct SizeReading {
  double path_m = 0;
  double ratio = 0;
};

// The line 1/ratio = intercept + slope * path_m; empty unless the readings make one (see Config).
struct SizeTrendLine {
  double intercept = 0;
  double slope = 0;  // per metre; negative while approaching
  int used = 0;      // readings the line was fitted to
  // The odometer reading where 1/ratio reaches 1: the taught end.
  double end_path_m() const { return (1.0 - intercept) / slope; }
};
std::optional<SizeTrendLine> fit_size_trend(const std::vector<SizeReading>& readings, const EndTrendConfig& config);

class EndTrend {
 public:
  using Config = EndTrendConfig;  // mission.end_trend_* in JSON
  explicit EndTrend(Config config) : config_(config) {}

  // A reading in the end zone; the oldest goes beyond max_points. Ratios below min_ratio are ignored.
  void add(double path_m, double ratio);
  void clear() { readings_.clear(); }
  // The odometer reading of the end, when the readings make a trustworthy line.
  std::optional<double> end_path_m() const;
  // Whether the path flown has reached the end the readings point at.
  bool reached(double path_m) const;
  const std::vector<SizeReading>& readings() const { return readings_; }

 private:
  Config config_;
  std::vector<SizeReading> readings_;
};

}  // namespace semvtr
