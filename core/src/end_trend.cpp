#include "semvtr/core/end_trend.hpp"

#include <algorithm>
#include <cmath>

namespace semvtr {

namespace {

// Least squares of 1/ratio against path_m over the readings, skipping index `skip` (-1: none).
std::optional<SizeTrendLine> least_squares(const std::vector<SizeReading>& r, int skip) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int i = 0; i < static_cast<int>(r.size()); ++i) {
    if (i == skip) continue;
    const double x = r[static_cast<std::size_t>(i)].path_m, y = 1.0 / r[static_cast<std::size_t>(i)].ratio;
    n += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double var = n * sxx - sx * sx;
  if (n < 2 || var <= 1e-12) return std::nullopt;
  const double slope = (n * sxy - sx * sy) / var;
  return SizeTrendLine{(sy - slope * sx) / n, slope, static_cast<int>(n)};
}

double residual(const SizeTrendLine& line, const SizeReading& r) {
  return std::abs(1.0 / r.ratio - (line.intercept + line.slope * r.path_m));
}

// The metres flown between the first and last readings the line was fitted to.
double span_m(const std::vector<SizeReading>& r, int skip) {
  double lo = INFINITY, hi = -INFINITY;
  for (int i = 0; i < static_cast<int>(r.size()); ++i) {
    if (i == skip) continue;
    lo = std::min(lo, r[static_cast<std::size_t>(i)].path_m);
    hi = std::max(hi, r[static_cast<std::size_t>(i)].path_m);
  }
  return hi - lo;
}

}  // namespace

std::optional<SizeTrendLine> fit_size_trend(const std::vector<SizeReading>& readings, const EndTrendConfig& config) {
  auto line = least_squares(readings, -1);
  if (!line) return std::nullopt;
  // The reading the line disagrees with most, left out when it disagrees beyond max_residual
  // with the line of the others (a look-alike pair or a cut box can read any size).
  int worst = -1;
  double worst_residual = 0;
  for (int i = 0; i < static_cast<int>(readings.size()); ++i) {
    const double e = residual(*line, readings[static_cast<std::size_t>(i)]);
    if (e > worst_residual) worst = i, worst_residual = e;
  }
  int skip = -1;
  if (worst >= 0 && worst_residual > config.max_residual) {
    const auto others = least_squares(readings, worst);
    if (!others) return std::nullopt;
    line = others;
    skip = worst;
  }
  if (line->used < config.min_points || span_m(readings, skip) < config.min_span_m ||
      line->slope > -config.min_slope_per_m)
    return std::nullopt;
  return line;
}

void EndTrend::add(double path_m, double ratio) {
  if (!config_.enabled || !(ratio >= config_.min_ratio) || !std::isfinite(path_m)) return;
  readings_.push_back({path_m, ratio});
  const auto keep = static_cast<std::size_t>(std::max(config_.max_points, 2));
  if (readings_.size() > keep) readings_.erase(readings_.begin(), readings_.end() - static_cast<std::ptrdiff_t>(keep));
}

std::optional<double> EndTrend::end_path_m() const {
  if (!config_.enabled || readings_.empty()) return std::nullopt;
  const auto line = fit_size_trend(readings_, config_);
  if (!line) return std::nullopt;
  const double end = line->end_path_m();
  if (end - readings_.back().path_m > config_.max_ahead_m) return std::nullopt;
  return end;
}

bool EndTrend::reached(double path_m) const {
  const auto end = end_path_m();
  return end && path_m >= *end;
}

}  // namespace semvtr
