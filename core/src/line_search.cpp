#include "detail/line_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace semvtr::detail {

std::vector<double> velocities(const MatcherConfig& config) {
  std::vector<double> v;
  const int steps =
      static_cast<int>(std::floor((config.velocity_max - config.velocity_min) / config.velocity_step + 1e-9));
  for (int s = 0; s <= steps; ++s) v.push_back(config.velocity_min + s * config.velocity_step);
  return v;
}

double prior_exponent(int i, const PriorBand& band) {
  const double d = static_cast<double>(i) - band.center;
  return -0.5 * d * d / (band.sigma * band.sigma);
}

double prior_weight(int i, const PriorBand& band, const MatcherConfig& config) {
  if (!band.active) return 1.0;
  const double q = prior_exponent(i, band);
  // Far from the centre exp would give +0 anyway: the weight is the same without the call.
  const double g = q < kExpUnderflow ? 0.0 : std::exp(q);
  const double beta = static_cast<double>(i) >= band.center ? config.prior_beta_ahead : config.prior_beta_behind;
  return (1.0 + beta * g) / (1.0 + beta);
}

int line_cells(int end, double v, int observations, int keyframes) {
  int cells = 0;
  for (int age = 0; age < observations; ++age) {
    const int row = line_row(end, v, age);
    cells += row >= 0 && row < keyframes;
  }
  return cells;
}

namespace {

using Candidate = LineSearch::Candidate;

// The match of the best end (none: not found) and its margin over the best score outside the
// exclusion radius.
MatchResult result(const Candidate* best, double outside, const std::vector<double>& vel, const PriorBand& band) {
  MatchResult r;
  r.prior_applied = band.active;
  if (!best) return r;
  r.index = KeyframeIndex{best->end};
  r.velocity = vel[static_cast<std::size_t>(best->v)];
  r.sequence_score = best->sequence;
  r.score = best->score;
  r.margin = outside > 0 ? best->score / outside : std::numeric_limits<double>::infinity();
  return r;
}

// Picks the best end (ties: the lowest) and the best score outside its exclusion radius.
MatchResult finish(const std::vector<Candidate>& per_end, const std::vector<double>& vel, const MatcherConfig& config,
                   const PriorBand& band) {
  const Candidate* best = nullptr;
  for (const auto& c : per_end)
    if (!best || c.score > best->score || (c.score == best->score && c.end < best->end)) best = &c;
  if (!best) return result(nullptr, 0, vel, band);
  std::vector<double> by_end(static_cast<std::size_t>(per_end.back().end + 1), 0.0);
  for (const auto& c : per_end) by_end[static_cast<std::size_t>(c.end)] = c.score;
  const auto [x_lo, x_hi] = excluded_ends(best->end, best->score, 0, static_cast<int>(by_end.size()), config,
                                          [&by_end](int e) { return by_end[static_cast<std::size_t>(e)]; });
  double outside = 0;
  for (const auto& c : per_end)
    if (c.end < x_lo || c.end > x_hi) outside = std::max(outside, c.score);
  return result(best, outside, vel, band);
}

// top[e] = max(top[e], a[e]); restrict parameters, so that it vectorizes.
template <std::size_t N> void max_into(float* __restrict top, const float* __restrict a) {
  for (std::size_t e = 0; e < N; ++e) {
    const float x = a[e], t = top[e];
    top[e] = t < x ? x : t;
  }
}

}  // namespace

LineSearch::LineSearch(int keyframes, const MatcherConfig& config)
    : config_(config), keyframes_(keyframes), velocities_(velocities(config)) {
  top_.resize(static_cast<std::size_t>(kTile));
  score_.resize(static_cast<std::size_t>(keyframes));
  tile_v_.resize(static_cast<std::size_t>(kTile));
  tile_max_.reserve(static_cast<std::size_t>(keyframes / kTile + 1));
}

std::pair<int, int> LineSearch::rows_read(int lo_end, int hi_end, int age) const {
  return {line_row(lo_end, config_.velocity_max, age), line_row(hi_end - 1, config_.velocity_min, age) + 1};
}

// Scatter: each non-zero cell adds itself to every line through it, so the work is
// cells x velocities, not keyframes x velocities x window. Tile by tile of ends, only the
// running best keeps its velocity; the rest keep their score, for the margin.
MatchResult LineSearch::best(const std::vector<const SparseColumn*>& columns, int lo, int hi, const PriorBand& band) {
  const int n = static_cast<int>(columns.size());
  if (n == 0 || lo >= hi) return {};
  extend_shifts(n);
  start_cursors(columns, lo, hi);
  best_ = Candidate{};
  tile_max_.clear(), tile_.clear();
  for (int e0 = lo; e0 < hi; e0 += kTile) {
    const int e1 = std::min(hi, e0 + kTile);
    tile_max_.push_back(0), tile_.push_back(Tile::empty);
    if (accumulate(columns, e0, e1)) evaluate(e0, e1, n, band);
  }
  if (best_.end < 0) return result(nullptr, 0, velocities_, band);
  return result(&best_, outside(columns, lo, hi, band), velocities_, band);
}

// Shifts (and the tile's margin) for lines of `observations` cells.
void LineSearch::extend_shifts(int observations) {
  if (static_cast<int>(shift_.size()) >= observations) return;
  while (static_cast<int>(shift_.size()) < observations) {
    const int age = static_cast<int>(shift_.size());
    std::vector<int>& s = shift_.emplace_back();
    for (double v : velocities_) s.push_back(line_row(0, -v, age));
    margin_ = std::max(margin_, s.back() - s.front());
  }
  stride_ = kTile + 2 * margin_;
  acc_.assign(static_cast<std::size_t>(stride_) * velocities_.size(), 0.0f);
  offset_.clear();
  for (const auto& s : shift_) {
    std::vector<int>& o = offset_.emplace_back();
    for (std::size_t v = 0; v < s.size(); ++v) o.push_back(static_cast<int>(v) * stride_ + s[v]);
  }
}

// Each column's cursor at its first cell that a search over ends [lo, hi) reads.
void LineSearch::start_cursors(const std::vector<const SparseColumn*>& columns, int lo, int hi) {
  const int n = static_cast<int>(columns.size());
  cursor_.resize(static_cast<std::size_t>(n));
  for (int age = 0; age < n; ++age) {
    const auto& index = columns[static_cast<std::size_t>(n - 1 - age)]->index;
    const auto first = std::lower_bound(index.begin(), index.end(), rows_read(lo, hi, age).first);
    cursor_[static_cast<std::size_t>(age)] = static_cast<std::size_t>(first - index.begin());
  }
}

// Sums every line ending in [e0, e1) into acc_, age by age as the whole-route scatter did, so
// the float sums are the same. False when no cell reaches the tile.
bool LineSearch::accumulate(const std::vector<const SparseColumn*>& columns, int e0, int e1) {
  const int n = static_cast<int>(columns.size());
  const std::size_t lines = velocities_.size();  // per end
  bool any = false;
  for (int age = 0; age < n; ++age) {
    const SparseColumn& col = *columns[static_cast<std::size_t>(n - 1 - age)];
    const std::vector<int>& shift = shift_[static_cast<std::size_t>(age)];
    const int* offset = offset_[static_cast<std::size_t>(age)].data();
    // Tiles go up the route, so each column's first cell for the tile only moves forward.
    std::size_t& first = cursor_[static_cast<std::size_t>(age)];
    const std::size_t cells = col.index.size();
    while (first < cells && col.index[first] < e0 - shift.back()) ++first;
    std::size_t i = first;
    if (i == cells || col.index[i] >= e1 - shift.front()) continue;
    if (!any) std::fill(acc_.begin(), acc_.end(), 0.0f), any = true;
    for (; i < cells && col.index[i] < e1 - shift.front(); ++i) {
      const float s = col.score[i];
      const int base = margin_ + col.index[i] - e0;
      for (std::size_t v = 0; v < lines; ++v) acc_[static_cast<std::size_t>(base + offset[v])] += s;
    }
  }
  return any;
}

// The best line of an end near the route's ends, where each line is judged on the cells that
// exist.
LineSearch::Candidate LineSearch::edge_candidate(int end, int e0, int n) const {
  Candidate c{end, 0, -1, 0};
  for (int v = 0; v < static_cast<int>(velocities_.size()); ++v) {
    const int cells = line_cells(end, velocities_[static_cast<std::size_t>(v)], n, keyframes_);
    if (cells < min_line_cells(n)) continue;
    const double seq = acc_[at(v, end, e0)] / static_cast<double>(cells);
    if (seq > c.sequence) c = {end, v, seq, 0};
  }
  return c;
}

// The best line of an end whose lines all have n cells: the first largest sum.
LineSearch::Candidate LineSearch::whole_candidate(int end, int e0, int n) const {
  const auto e = static_cast<std::size_t>(end - e0);
  Candidate c{end, 0, top_[e] / static_cast<double>(n), 0};
  while (acc_[at(c.v, end, e0)] != top_[e]) ++c.v;
  return c;
}

// top_: the largest line sum of each end of the tile, over a whole tile so that it vectorizes.
void LineSearch::tile_top(int e0) {
  std::copy_n(acc_.begin() + static_cast<std::ptrdiff_t>(at(0, e0, e0)), kTile, top_.begin());
  for (int v = 1; v < static_cast<int>(velocities_.size()); ++v)
    max_into<kTile>(top_.data(), acc_.data() + at(v, e0, e0));
}

// Ends of [e0, e1) that are away from the route's ends, so that every line has all n cells,
// and on one side of the prior's centre, far enough that its weight is the same at all of them.
bool LineSearch::flat(int e0, int e1, int n, const PriorBand& band) const {
  const bool whole =
      e0 >= -line_row(0, config_.velocity_max, n - 1) && e1 <= keyframes_ - line_row(0, config_.velocity_min, n - 1);
  if (!whole || !band.active) return whole;
  if (band.center >= e0 && band.center <= e1 - 1) return false;
  const int nearest = band.center < e0 ? e0 : e1 - 1;
  return prior_exponent(nearest, band) < kExpUnderflow;
}

// Keeps the tile's largest score and the best end so far (ties: the lowest end). Only a new
// best needs its velocity.
void LineSearch::evaluate(int e0, int e1, int n, const PriorBand& band) {
  tile_top(e0);
  if (n < min_line_cells(n)) return;  // no line has enough cells
  if (flat(e0, e1, n, band)) return flat_tile(e0, e1, n, band);
  end_scores(e0, e1, n, band);
  tile_.back() = Tile::scored;
  for (int end = e0; end < e1; ++end) {
    const double score = score_[static_cast<std::size_t>(end)];
    if (score <= 0) continue;
    tile_max_.back() = std::max(tile_max_.back(), score);
    if (best_.end >= 0 && score <= best_.score) continue;
    const int v = tile_v_[static_cast<std::size_t>(end - e0)];
    best_ = v >= 0 ? edge_candidate(end, e0, n) : whole_candidate(end, e0, n);
    best_.score = score;
  }
}

// A flat tile: mean and weight grow with the sum, so the first largest sum is its best end.
void LineSearch::flat_tile(int e0, int e1, int n, const PriorBand& band) {
  tile_.back() = Tile::flat;
  std::size_t arg = 0;
  for (std::size_t e = 1; e < static_cast<std::size_t>(e1 - e0); ++e)
    if (top_[e] > top_[arg]) arg = e;
  if (top_[arg] <= 0) return;
  const int end = e0 + static_cast<int>(arg);
  const double score = top_[arg] / static_cast<double>(n) * prior_weight(end, band, config_);
  tile_max_.back() = score;
  if (best_.end >= 0 && score <= best_.score) return;
  best_ = whole_candidate(end, e0, n);
  best_.score = score;
}

// Each end's best score after the prior into score_ (0 if none), and into tile_v_ its
// velocity if the end is near the route's ends (-1: every line has n cells).
void LineSearch::end_scores(int e0, int e1, int n, const PriorBand& band) {
  const int whole_lo = -line_row(0, config_.velocity_max, n - 1);
  const int whole_hi = keyframes_ - line_row(0, config_.velocity_min, n - 1);
  for (int end = e0; end < e1; ++end) {
    const auto e = static_cast<std::size_t>(end - e0);
    const bool whole = end >= whole_lo && end < whole_hi;
    const Candidate c = whole ? Candidate{end, -1, top_[e] / static_cast<double>(n), 0} : edge_candidate(end, e0, n);
    tile_v_[e] = whole ? -1 : c.v;
    score_[static_cast<std::size_t>(end)] = c.sequence > 0 ? c.sequence * prior_weight(end, band, config_) : 0.0;
  }
}

// Each end of tile t into score_: a flat tile's ends are summed again.
void LineSearch::score_tile(const std::vector<const SparseColumn*>& columns, std::size_t t, int lo, int hi,
                            const PriorBand& band) {
  if (tile_[t] != Tile::flat) return;
  const int e0 = lo + static_cast<int>(t) * kTile, e1 = std::min(hi, e0 + kTile);
  start_cursors(columns, e0, e1);
  accumulate(columns, e0, e1);
  tile_top(e0);
  end_scores(e0, e1, static_cast<int>(columns.size()), band);
  tile_[t] = Tile::scored;
}

// The best score of the ends beyond the excluded ones around the best end (excluded_ends): the
// tiles clear of them by their maxima, the others end by end, flat ones summed again.
double LineSearch::outside(const std::vector<const SparseColumn*>& columns, int lo, int hi, const PriorBand& band) {
  const int reach = std::max(config_.exclusion_radius, config_.plateau_radius);
  for (std::size_t t = 0; t < tile_max_.size(); ++t) {
    const int e0 = lo + static_cast<int>(t) * kTile, e1 = std::min(hi, e0 + kTile);
    if (e1 - 1 >= best_.end - reach && e0 <= best_.end + reach) score_tile(columns, t, lo, hi, band);
  }
  const auto end_score = [&](int e) {
    return tile_[static_cast<std::size_t>((e - lo) / kTile)] == Tile::empty ? 0.0 : score_[static_cast<std::size_t>(e)];
  };
  const auto [x_lo, x_hi] = excluded_ends(best_.end, best_.score, lo, hi, config_, end_score);
  double out = 0;
  for (std::size_t t = 0; t < tile_max_.size(); ++t) {
    const int e0 = lo + static_cast<int>(t) * kTile, e1 = std::min(hi, e0 + kTile);
    if (e1 - 1 < x_lo || e0 > x_hi) {
      out = std::max(out, tile_max_[t]);
      continue;
    }
    if (tile_[t] == Tile::empty) continue;
    score_tile(columns, t, lo, hi, band);
    for (int end = e0; end < e1; ++end)
      if (end < x_lo || end > x_hi) out = std::max(out, score_[static_cast<std::size_t>(end)]);
  }
  return out;
}

MatchResult brute_force_lines(const std::vector<SparseColumn>& columns, int keyframes, const MatcherConfig& config,
                              const PriorBand& band) {
  const auto vel = velocities(config);
  const int n = static_cast<int>(columns.size());
  std::vector<Candidate> per_end;
  if (n == 0) return {};
  for (int end = 0; end < keyframes; ++end) {
    Candidate best{end, 0, -1, -1};
    for (std::size_t v = 0; v < vel.size(); ++v) {
      double sum = 0;
      int cells = 0;
      for (int age = 0; age < n; ++age) {
        const int row = line_row(end, vel[v], age);
        if (row < 0 || row >= keyframes) continue;
        sum += columns[static_cast<std::size_t>(n - 1 - age)].at(row);
        ++cells;
      }
      if (cells < min_line_cells(n)) continue;
      if (sum / cells > best.sequence) best = {end, static_cast<int>(v), sum / cells, 0};
    }
    best.score = best.sequence * prior_weight(end, band, config);
    if (best.sequence > 0) per_end.push_back(best);
  }
  return finish(per_end, vel, config, band);
}

}  // namespace semvtr::detail
