#pragma once
// One seed turned into another that shares no bits' pattern with it (the splitmix64 finaliser):
// seeds n and n + 1 give unrelated random streams.

#include <cstdint>

namespace semvtr {

constexpr std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace semvtr
