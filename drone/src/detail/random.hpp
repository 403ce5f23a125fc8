#pragma once
// Random draws written out here rather than taken from <random>'s distributions, whose algorithms
// differ between standard libraries: a seed then replays a trial on any platform.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <random>

namespace semvtr::detail {

// Uniform in [0, 1).
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

inline double uniform(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * uniform01(rng); }

// Uniform in 0..n-1; n > 0.
inline std::size_t uniform_index(std::mt19937_64& rng, std::size_t n) {
  const auto i = static_cast<std::size_t>(uniform01(rng) * static_cast<double>(n));
  return i < n ? i : n - 1;
}

// Standard normal (Box-Muller, one value per call, no hidden state).
inline double normal(std::mt19937_64& rng) {
  const double u1 = 1.0 - uniform01(rng);  // (0, 1]
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// Poisson with mean `mean` >= 0 (Knuth's product of uniforms, in chunks to avoid underflow).
inline int poisson(std::mt19937_64& rng, double mean) {
  int count = 0;
  while (mean > 0) {
    const double chunk = mean < 200 ? mean : 200;
    mean -= chunk;
    const double limit = std::exp(-chunk);
    double product = uniform01(rng);
    while (product > limit) {
      ++count;
      product *= uniform01(rng);
    }
  }
  return count;
}

}  // namespace semvtr::detail
