#include "detail/assignment.hpp"

#include <algorithm>
#include <limits>

namespace semvtr::detail {

// Kuhn-Munkres on the square padding of the cost matrix (cost = max weight - weight), with
// potentials; O(n^3), n = max(rows, cols).
std::vector<int> max_weight_assignment(const std::vector<float>& weights, int rows, int cols) {
  const int n = std::max(rows, cols);
  std::vector<int> result(static_cast<std::size_t>(rows), -1);
  if (n == 0) return result;
  float top = 0;
  for (float w : weights) top = std::max(top, w);
  const auto cost = [&](int r, int c) -> double {
    const float w = (r < rows && c < cols) ? weights[static_cast<std::size_t>(r * cols + c)] : 0.0f;
    return static_cast<double>(top - std::max(w, 0.0f));
  };
  const double inf = std::numeric_limits<double>::infinity();
  // 1-based arrays as in the classic formulation; p[j] = row assigned to column j.
  std::vector<double> u(n + 1, 0), v(n + 1, 0);
  std::vector<int> p(n + 1, 0), way(n + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(n + 1, inf);
    std::vector<char> used(n + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) minv[j] = cur, way[j] = j0;
        if (minv[j] < delta) delta = minv[j], j1 = j;
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) u[p[j]] += delta, v[j] -= delta;
        else minv[j] -= delta;
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= n; ++j) {
    const int r = p[j] - 1, c = j - 1;
    if (r < rows && c < cols && weights[static_cast<std::size_t>(r * cols + c)] > 0) result[r] = c;
  }
  return result;
}

}  // namespace semvtr::detail
