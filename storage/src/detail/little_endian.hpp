#pragma once
// Little-endian byte writing and bounds-checked reading, independent of the host's byte order.

#include <bit>
#include <cstddef>
#include <cstdint>

namespace semvtr::detail {

// Writes front to back into a buffer the caller sized.
class ByteWriter {
 public:
  explicit ByteWriter(std::uint8_t* out) : p_(out) {}
  void u8(std::uint8_t v) { *p_++ = v; }
  void u16(std::uint16_t v) {
    *p_++ = static_cast<std::uint8_t>(v);
    *p_++ = static_cast<std::uint8_t>(v >> 8);
  }
  void u32(std::uint32_t v) {
    for (int shift = 0; shift < 32; shift += 8) *p_++ = static_cast<std::uint8_t>(v >> shift);
  }
  void u64(std::uint64_t v) {
    for (int shift = 0; shift < 64; shift += 8) *p_++ = static_cast<std::uint8_t>(v >> shift);
  }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }

 private:
  std::uint8_t* p_;
};

inline std::uint32_t get_u32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 | std::uint32_t{p[3]} << 24;
}

// Reads a payload front to back; `ok()` turns false (and reads yield 0) past the end.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  bool ok() const { return ok_; }
  std::uint8_t u8() { return take(1) ? p_[-1] : 0; }
  std::uint16_t u16() { return take(2) ? static_cast<std::uint16_t>(p_[-2] | p_[-1] << 8) : 0; }
  std::uint64_t u64() {
    if (!take(8)) return 0;
    std::uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = v << 8 | p_[i - 8];
    return v;
  }
  double f64() { return std::bit_cast<double>(u64()); }
  std::uint32_t u32() { return take(4) ? get_u32(p_ - 4) : 0; }
  float f32() { return std::bit_cast<float>(u32()); }
  // The next n bytes, or nullptr (and !ok()) when fewer remain.
  const std::uint8_t* bytes(std::size_t n) { return take(n) ? p_ - n : nullptr; }

 private:
  bool take(std::size_t n) {
    if (!ok_ || remaining() < n) return ok_ = false;
    p_ += n;
    return true;
  }
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  bool ok_ = true;
};

}  // namespace semvtr::detail
