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

double prior_weight(int i, const PriorBand& band, const MatcherConfig& config) {
  if (!band.active) return 1.0;
  const double d = static_cast<double>(i) - band.center;
  const double g = std::exp(-0.5 * d * d / (band.sigma * band.sigma));
  const double beta = d >= 0 ? config.prior_beta_ahead : config.prior_beta_behind;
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

// Picks the best end and its margin over the best end outside the exclusion radius.
struct Candidate {
  int end = -1, v = 0;
  double sequence = 0, score = 0;
};

MatchResult finish(const std::vector<Candidate>& per_end, const std::vector<double>& vel,
                   const MatcherConfig& config, const PriorBand& band) {
  MatchResult r;
  r.prior_applied = band.active;
  const Candidate* best = nullptr;
  for (const auto& c : per_end)
    if (!best || c.score > best->score || (c.score == best->score && c.end < best->end)) best = &c;
  if (!best) return r;
  double outside = 0;
  for (const auto& c : per_end)
    if (std::abs(c.end - best->end) > config.exclusion_radius) outside = std::max(outside, c.score);
  r.index = KeyframeIndex{best->end};
  r.velocity = vel[static_cast<std::size_t>(best->v)];
  r.sequence_score = best->sequence;
  r.score = best->score;
  r.margin = outside > 0 ? best->score / outside : std::numeric_limits<double>::infinity();
  return r;
}

}  // namespace

LineSearch::LineSearch(int keyframes, const MatcherConfig& config)
    : config_(config), velocities_(velocities(config)) {
  acc_.resize(static_cast<std::size_t>(keyframes) * velocities_.size());
  stamp_.assign(static_cast<std::size_t>(keyframes), 0);
}

std::pair<int, int> LineSearch::rows_read(int lo_end, int hi_end, int age) const {
  return {line_row(lo_end, config_.velocity_max, age), line_row(hi_end - 1, config_.velocity_min, age) + 1};
}

// Scatter: each non-zero cell adds itself to every line through it, so the work is
// cells x velocities, not keyframes x velocities x window.
MatchResult LineSearch::best(const std::vector<const SparseColumn*>& columns, int lo, int hi,
                             const PriorBand& band) {
  const int n = static_cast<int>(columns.size());
  const std::size_t V = velocities_.size();
  if (n == 0 || lo >= hi) return {};
  if (++generation_ == 0) std::fill(stamp_.begin(), stamp_.end(), 0), generation_ = 1;
  std::vector<int> touched;
  std::vector<int> shift(V);
  for (int age = 0; age < n; ++age) {
    const SparseColumn& col = *columns[static_cast<std::size_t>(n - 1 - age)];
    for (std::size_t v = 0; v < V; ++v) shift[v] = line_row(0, -velocities_[v], age);
    const auto [row_lo, row_hi] = rows_read(lo, hi, age);
    auto it = std::lower_bound(col.index.begin(), col.index.end(), row_lo);
    for (; it != col.index.end() && *it < row_hi; ++it) {
      const float s = col.score[static_cast<std::size_t>(it - col.index.begin())];
      for (std::size_t v = 0; v < V; ++v) {
        const int end = *it + shift[v];
        if (end < lo || end >= hi) continue;
        const auto e = static_cast<std::size_t>(end);
        if (stamp_[e] != generation_) {
          stamp_[e] = generation_;
          std::fill_n(acc_.begin() + static_cast<std::ptrdiff_t>(e * V), V, 0.0f);
          touched.push_back(end);
        }
        acc_[e * V + v] += s;
      }
    }
  }
  std::vector<Candidate> per_end;
  per_end.reserve(touched.size());
  const int keyframes = static_cast<int>(stamp_.size());
  const int min_cells = min_line_cells(n);
  for (int end : touched) {
    const float* a = &acc_[static_cast<std::size_t>(end) * V];
    // Away from the route's ends every line has all n cells; only near them count each line.
    const bool whole = line_row(end, config_.velocity_max, n - 1) >= 0 &&
                       line_row(end, config_.velocity_min, n - 1) < keyframes;
    Candidate best{end, 0, -1, 0};
    for (std::size_t v = 0; v < V; ++v) {
      const int cells = whole ? n : line_cells(end, velocities_[v], n, keyframes);
      if (cells < min_cells) continue;
      const double seq = a[v] / static_cast<double>(cells);
      if (seq > best.sequence) best = {end, static_cast<int>(v), seq, 0};
    }
    if (best.sequence <= 0) continue;
    best.score = best.sequence * prior_weight(end, band, config_);
    per_end.push_back(best);
  }
  return finish(per_end, velocities_, config_, band);
}

MatchResult brute_force_lines(const std::vector<SparseColumn>& columns, int keyframes,
                              const MatcherConfig& config, const PriorBand& band) {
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
