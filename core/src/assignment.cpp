#include "detail/assignment.hpp"

#include <algorithm>
#include <array>
#include <limits>

namespace semvtr::detail {

namespace {

// Working arrays of Kuhn-Munkres, 1-based as in the classic formulation, n + 1 entries each.
struct Work {
  double *u, *v, *minv;
  int *p, *way;  // p[j] = row assigned to column j
  char* used;
};

// Kuhn-Munkres on the square padding of the cost matrix (cost = max weight - weight), with
// potentials; O(n^3), n = max(rows, cols).
void solve(const float* weights, int rows, int cols, int n, Work w, int* result) {
  float top = 0;
  for (int k = 0; k < rows * cols; ++k) top = std::max(top, weights[k]);
  const auto cost = [&](int r, int c) -> double {
    const float x = (r < rows && c < cols) ? weights[r * cols + c] : 0.0f;
    return static_cast<double>(top - std::max(x, 0.0f));
  };
  const double inf = std::numeric_limits<double>::infinity();
  std::fill_n(w.u, n + 1, 0.0), std::fill_n(w.v, n + 1, 0.0);
  std::fill_n(w.p, n + 1, 0), std::fill_n(w.way, n + 1, 0);
  for (int i = 1; i <= n; ++i) {
    w.p[0] = i;
    int j0 = 0;
    std::fill_n(w.minv, n + 1, inf), std::fill_n(w.used, n + 1, 0);
    do {
      w.used[j0] = 1;
      const int i0 = w.p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (w.used[j]) continue;
        const double cur = cost(i0 - 1, j - 1) - w.u[i0] - w.v[j];
        if (cur < w.minv[j]) w.minv[j] = cur, w.way[j] = j0;
        if (w.minv[j] < delta) delta = w.minv[j], j1 = j;
      }
      for (int j = 0; j <= n; ++j) {
        if (w.used[j])
          w.u[w.p[j]] += delta, w.v[j] -= delta;
        else
          w.minv[j] -= delta;
      }
      j0 = j1;
    } while (w.p[j0] != 0);
    do {
      const int j1 = w.way[j0];
      w.p[j0] = w.p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::fill_n(result, rows, -1);
  for (int j = 1; j <= n; ++j) {
    const int r = w.p[j] - 1, c = j - 1;
    if (r < rows && c < cols && weights[r * cols + c] > 0) result[r] = c;
  }
}

constexpr int kSmall = 16;

}  // namespace

void max_weight_assignment(const float* weights, int rows, int cols, int* result) {
  const int n = std::max(rows, cols);
  if (n == 0) return;
  if (n < kSmall) {
    std::array<double, kSmall> u, v, minv;
    std::array<int, kSmall> p, way;
    std::array<char, kSmall> used;
    solve(weights, rows, cols, n, {u.data(), v.data(), minv.data(), p.data(), way.data(), used.data()}, result);
    return;
  }
  const auto m = static_cast<std::size_t>(n + 1);
  std::vector<double> u(m), v(m), minv(m);
  std::vector<int> p(m), way(m);
  std::vector<char> used(m);
  solve(weights, rows, cols, n, {u.data(), v.data(), minv.data(), p.data(), way.data(), used.data()}, result);
}

std::vector<int> max_weight_assignment(const std::vector<float>& weights, int rows, int cols) {
  std::vector<int> result(static_cast<std::size_t>(rows), -1);
  max_weight_assignment(weights.data(), rows, cols, result.data());
  return result;
}

}  // namespace semvtr::detail
