#pragma once
// What every harness shares: the invariant check and a reader that cuts the fuzz input into the
// pieces a harness needs (bytes, length-prefixed chunks, lines).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <string_view>

namespace semvtr::fuzz {

// A broken invariant aborts, so that libFuzzer (or the replay driver) keeps the input.
[[noreturn]] inline void broken(const char* what, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: fuzz invariant broken: %s\n", file, line, what);
  std::abort();
}

// Consumes the input front to back; past the end every read is empty or zero.
class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : bytes_(data, size) {}

  bool empty() const { return bytes_.empty(); }
  std::uint8_t u8() {
    if (bytes_.empty()) return 0;
    const std::uint8_t v = bytes_.front();
    bytes_ = bytes_.subspan(1);
    return v;
  }
  std::span<const std::uint8_t> take(std::size_t n) {
    n = std::min(n, bytes_.size());
    const auto out = bytes_.first(n);
    bytes_ = bytes_.subspan(n);
    return out;
  }
  // A chunk of u16 little-endian length, then that many bytes (fewer at the end).
  std::span<const std::uint8_t> chunk() {
    const std::size_t n = u8() | std::size_t{u8()} << 8;
    return take(n);
  }
  // Up to the next '\n' (dropped) or the end.
  std::string_view line() {
    std::size_t n = 0;
    while (n < bytes_.size() && bytes_[n] != '\n') ++n;
    const std::string_view out = text(take(n));
    take(1);
    return out;
  }
  std::span<const std::uint8_t> rest() { return take(bytes_.size()); }

  static std::string_view text(std::span<const std::uint8_t> b) {
    return {reinterpret_cast<const char*>(b.data()), b.size()};
  }

 private:
  std::span<const std::uint8_t> bytes_;
};

}  // namespace semvtr::fuzz

#define FUZZ_CHECK(condition) ((condition) ? void() : ::semvtr::fuzz::broken(#condition, __FILE__, __LINE__))

// Defined by each harness: one input, 0 always (a finding aborts instead).
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
