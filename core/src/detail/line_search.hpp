#pragma once
// The SeqSLAM line search over sparse score columns: for each end keyframe i and velocity v,
// the mean of D along the line through (i, now) with slope v keyframes per observation.

#include <algorithm>
#include <cmath>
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
// The exponent of the bump g at keyframe i: g = exp(prior_exponent). It falls with the distance
// from the centre; below kExpUnderflow exp gives +0 (it does below about -745.1).
double prior_exponent(int i, const PriorBand& band);
inline constexpr double kExpUnderflow = -750.0;

// The ends the margin is not taken over: the exclusion radius around the best end, widened to
// the run of ends next to it that score at least plateau_fraction of it (gaps of plateau_gap
// ends allowed, at most plateau_radius either side). A drone standing still sees the same view
// along a straight stretch: that is one place, uncertain along the route, not two. score(end) is
// an end's score after the prior.
template <class Score>
std::pair<int, int> excluded_ends(int best, double best_score, int lo, int hi, const MatcherConfig& config,
                                  Score&& score) {
  int first = best, last = best;
  if (config.plateau_radius > 0 && best_score > 0) {
    const double threshold = best_score * config.plateau_fraction;
    for (int e = best + 1, miss = 0; e < std::min(hi, best + config.plateau_radius + 1); ++e)
      if (score(e) >= threshold)
        last = e, miss = 0;
      else if (++miss > config.plateau_gap)
        break;
    for (int e = best - 1, miss = 0; e >= std::max(lo, best - config.plateau_radius); --e)
      if (score(e) >= threshold)
        first = e, miss = 0;
      else if (++miss > config.plateau_gap)
        break;
  }
  return {std::min(first, best - config.exclusion_radius), std::max(last, best + config.exclusion_radius)};
}

class LineSearch {
 public:
  LineSearch(int keyframes, const MatcherConfig& config);
  // Rows [lo, hi) that a search over ends [lo_end, hi_end) reads in the column `age` back.
  std::pair<int, int> rows_read(int lo_end, int hi_end, int age) const;
  // columns oldest first; every column covers what it is read at.
  MatchResult best(const std::vector<const SparseColumn*>& columns, int lo, int hi, const PriorBand& band);

  // The best line of one end.
  struct Candidate {
    int end = -1, v = 0;
    double sequence = 0, score = 0;
  };

 private:
  // Ends are searched in tiles so that the tile's line sums stay in L1.
  static constexpr int kTile = 256;
  void extend_shifts(int observations);
  void start_cursors(const std::vector<const SparseColumn*>& columns, int lo, int hi);
  std::size_t at(int v, int end, int e0) const { return static_cast<std::size_t>(v * stride_ + margin_ + end - e0); }
  bool accumulate(const std::vector<const SparseColumn*>& columns, int e0, int e1);
  void tile_top(int e0);
  bool flat(int e0, int e1, int n, const PriorBand& band) const;
  void evaluate(int e0, int e1, int n, const PriorBand& band);
  void flat_tile(int e0, int e1, int n, const PriorBand& band);
  void end_scores(int e0, int e1, int n, const PriorBand& band);
  Candidate edge_candidate(int end, int e0, int n) const;
  Candidate whole_candidate(int end, int e0, int n) const;
  void score_tile(const std::vector<const SparseColumn*>& columns, std::size_t t, int lo, int hi,
                  const PriorBand& band);
  double outside(const std::vector<const SparseColumn*>& columns, int lo, int hi, const PriorBand& band);

  MatcherConfig config_;
  int keyframes_ = 0;
  std::vector<double> velocities_;
  std::vector<std::vector<int>> shift_;  // [age][v]: rows from a line's end back to its cell
  // The tile's line sums, [at(v, end, e0)]: margin_ ends either side of the tile take the
  // lines of its cells that end outside it, so the scatter needs no bounds test.
  int margin_ = 0, stride_ = kTile;
  std::vector<std::vector<int>> offset_;  // [age][v]: v * stride_ + shift_[age][v]
  std::vector<float> acc_;
  std::vector<float> top_;           // [end - e0]: the end's largest line sum
  std::vector<std::size_t> cursor_;  // [age]: the column's first cell not behind the tile
  std::vector<double> score_;        // [end]: the end's best score after the prior, 0 if none
  std::vector<int> tile_v_;          // [end - e0]: its velocity, -1 if to be found from top_
  // Per tile, [(e0 - lo) / kTile]: its largest score, and whether score_ holds its ends.
  enum class Tile : char { empty, flat, scored };
  std::vector<double> tile_max_;
  std::vector<Tile> tile_;
  Candidate best_;
};

// Every line summed cell by cell: the reference the fast search must agree with.
MatchResult brute_force_lines(const std::vector<SparseColumn>& columns, int keyframes, const MatcherConfig& config,
                              const PriorBand& band);

}  // namespace semvtr::detail
