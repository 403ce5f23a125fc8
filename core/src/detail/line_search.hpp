#pragma once
// The SeqSLAM line search over sparse score columns: for each end keyframe i and velocity v,
// the mean of D along the line through (i, now) with slope v keyframes per observation.

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "detail/scene_index.hpp"
#include "semvtr/core/config.hpp"
#include "semvtr/core/sequence_matcher.hpp"

namespace semvtr::detail {

// The velocities searched, from velocity_min to velocity_max inclusive.
std::vector<double> velocities(const MatcherConfig& config);
// The row of the line ending at `end` with slope v, `age` observations back.
inline int line_row(int end, double v, int age) {
  return end - static_cast<int>(std::lround(v * static_cast<double>(age)));
}
// Cells of the line inside the route [0, keyframes): a line that runs off the route's start is
// judged on the part that exists, so a drone waiting at the start can localize before it moves.
int line_cells(int end, double v, int observations, int keyframes);
// Lines with fewer cells than this are not scored.
inline int min_line_cells(int observations) { return std::max(2, (observations + 1) / 2); }
// The temporality multiplier (1 + beta g) / (1 + beta) at keyframe i; 1 without a prior.
double prior_weight(int i, const PriorBand& band, const MatcherConfig& config);

class LineSearch {
 public:
  LineSearch(int keyframes, const MatcherConfig& config);
  // Rows [lo, hi) that a search over ends [lo_end, hi_end) reads in the column `age` back.
  std::pair<int, int> rows_read(int lo_end, int hi_end, int age) const;
  // columns oldest first; every column covers what it is read at.
  MatchResult best(const std::vector<const SparseColumn*>& columns, int lo, int hi,
                   const PriorBand& band);

 private:
  MatcherConfig config_;
  std::vector<double> velocities_;
  std::vector<float> acc_;  // [end * V + v]
  std::vector<std::uint32_t> stamp_;
  std::uint32_t generation_ = 0;
};

// Every line summed cell by cell: the reference the fast search must agree with.
MatchResult brute_force_lines(const std::vector<SparseColumn>& columns, int keyframes,
                              const MatcherConfig& config, const PriorBand& band);

}  // namespace semvtr::detail
