#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "detail/line_search.hpp"

using namespace semvtr;
using detail::SparseColumn;

namespace {

// `n` columns over `keyframes`, each keeping a cell with probability `density`.
std::vector<SparseColumn> random_columns(int keyframes, int n, double density, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<SparseColumn> columns(static_cast<std::size_t>(n));
  for (auto& col : columns) {
    col.lo = 0, col.hi = keyframes;
    for (int k = 0; k < keyframes; ++k)
      if (u(rng) < density) col.index.push_back(k), col.score.push_back(static_cast<float>(0.1 + 0.9 * u(rng)));
  }
  return columns;
}

// Cells of `score` along the line ending at `end` with slope v (no-op off the route).
void plant(std::vector<SparseColumn>& columns, int end, double v, float score) {
  const int n = static_cast<int>(columns.size());
  for (int age = 0; age < n; ++age) {
    SparseColumn& col = columns[static_cast<std::size_t>(n - 1 - age)];
    const int row = detail::line_row(end, v, age);
    if (row < 0 || row >= col.hi) continue;
    const auto it = std::lower_bound(col.index.begin(), col.index.end(), row);
    const auto i = it - col.index.begin();
    if (it != col.index.end() && *it == row)
      col.score[static_cast<std::size_t>(i)] = score;
    else
      col.index.insert(it, row), col.score.insert(col.score.begin() + i, score);
  }
}

MatchResult tiled(const std::vector<SparseColumn>& columns, int keyframes, const MatcherConfig& m,
                  const PriorBand& band) {
  detail::LineSearch search(keyframes, m);
  std::vector<const SparseColumn*> pointers;
  for (const auto& c : columns) pointers.push_back(&c);
  return search.best(pointers, 0, keyframes, band);
}

}  // namespace

TEST_CASE("the tiled line search finds the line summing every line finds", "[matcher]") {
  std::mt19937_64 rng(17);
  MatcherConfig fast, backwards;
  backwards.velocity_min = -1.0, backwards.velocity_max = 3.0, backwards.velocity_step = 0.3;
  backwards.window = 7;
  const PriorBand none, far{true, 40.0, 8.0};
  // Shorter than a tile, a few tiles and a ragged last one; windows filling up; with a prior.
  for (int keyframes : {30, 256, 1000, 2049})
    for (const MatcherConfig* m : {&fast, &backwards})
      for (int n : {1, 2, 5, m->window})
        for (const PriorBand* band : {&none, &far}) {
          auto columns = random_columns(keyframes, n, 0.05, rng);
          // The best line and the runner-up just past the start of a tile of 256 ends, where
          // the lines read cells of the tile before.
          plant(columns, std::min(keyframes - 1, 256 * static_cast<int>(rng() % 9) + 5), 1.5, 0.95f);
          plant(columns, std::min(keyframes - 1, 256 * static_cast<int>(rng() % 9) + 140), 0.75, 0.9f);
          const MatchResult a = tiled(columns, keyframes, *m, *band);
          const MatchResult b = detail::brute_force_lines(columns, keyframes, *m, *band);
          INFO("keyframes " << keyframes << " n " << n << " v_min " << m->velocity_min << " prior " << band->active);
          CHECK(a.index.value == b.index.value);
          CHECK(a.velocity == b.velocity);
          CHECK(a.score == Approx(b.score).epsilon(1e-6));
          CHECK(a.sequence_score == Approx(b.sequence_score).epsilon(1e-6));
          CHECK(a.margin == Approx(b.margin).epsilon(1e-6));
        }
}

TEST_CASE("the prior weight far from its centre is exactly the weight of a zero bump", "[matcher]") {
  MatcherConfig m;
  m.prior_beta_ahead = 2.0, m.prior_beta_behind = 1.0;
  const PriorBand band{true, 5000.0, 8.0};
  // Near the centre, and around and beyond the distance where exp underflows (38.6 sigma).
  for (int d = 0; d <= 400; ++d)
    for (int side : {-1, 1}) {
      const int i = 5000 + side * d;
      const double x = static_cast<double>(i) - band.center;
      const double beta = x >= 0 ? m.prior_beta_ahead : m.prior_beta_behind;
      const double g = std::exp(-0.5 * x * x / (band.sigma * band.sigma));
      CHECK(detail::prior_weight(i, band, m) == (1.0 + beta * g) / (1.0 + beta));
    }
}

TEST_CASE("in the middle of the route each end near the prior's centre has its own weight", "[matcher]") {
  std::mt19937_64 rng(23);
  MatcherConfig m;
  auto columns = random_columns(2049, m.window, 0.05, rng);
  // A weaker line at the centre and a stronger one the bump has mostly faded for.
  plant(columns, 603, 1.0, 0.6f);
  plant(columns, 620, 1.0, 0.65f);
  const PriorBand band{true, 600.0, 8.0};
  const MatchResult a = tiled(columns, 2049, m, band);
  const MatchResult b = detail::brute_force_lines(columns, 2049, m, band);
  CHECK(a.index.value == 603);
  CHECK(a.index.value == b.index.value);
  CHECK(a.score == Approx(b.score).epsilon(1e-6));
  CHECK(a.margin == Approx(b.margin).epsilon(1e-6));
}

TEST_CASE("the margin is taken beyond the run of ends that score like the best", "[matcher]") {
  std::mt19937_64 rng(29);
  MatcherConfig m;
  auto columns = random_columns(1000, m.window, 0.02, rng);
  // Lines of 0.9 ending every 4 keyframes over 100..160: one place, uncertain along the route;
  // another place at 600 with 0.72.
  for (int end = 100; end <= 160; end += 4) plant(columns, end, 1.0, 0.9f);
  plant(columns, 600, 1.0, 0.72f);
  const PriorBand none;
  const MatchResult a = tiled(columns, 1000, m, none);
  const MatchResult b = detail::brute_force_lines(columns, 1000, m, none);
  CHECK(a.index.value >= 100);
  CHECK(a.index.value <= 160);
  CHECK(a.margin == Approx(a.score / 0.72).epsilon(0.02));  // over the place at 600
  CHECK(a.margin == Approx(b.margin).epsilon(1e-6));
  m.plateau_radius = 0;  // the radius alone: another end of the run is the runner-up
  const MatchResult c = tiled(columns, 1000, m, none);
  CHECK(c.margin < 1.1);
  CHECK(c.margin == Approx(detail::brute_force_lines(columns, 1000, m, none).margin).epsilon(1e-6));
}
