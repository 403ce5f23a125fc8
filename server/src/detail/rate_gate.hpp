#pragma once
// A stream's rate limit.

#include <chrono>

namespace semvtr::server::detail {

// Fires at most `hz` times a second on average, however fast it is asked.
struct RateGate {
  using Clock = std::chrono::steady_clock;
  double hz = 10;
  Clock::time_point next{};
  bool due(Clock::time_point now) {
    if (hz <= 0 || now < next) return false;
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / hz));
    next = (now - next > period) ? now + period : next + period;
    return true;
  }
};

}  // namespace semvtr::server::detail
