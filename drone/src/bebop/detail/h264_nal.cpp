#include "bebop/detail/h264_nal.hpp"

#include <algorithm>
#include <vector>

#include "semvtr/drone/bebop/rtp.hpp"

namespace semvtr::bebop::detail {
namespace {

// The payload without emulation prevention bytes (00 00 03 -> 00 00).
std::vector<std::uint8_t> unescape(std::span<const std::uint8_t> nal) {
  std::vector<std::uint8_t> out;
  out.reserve(nal.size());
  int zeros = 0;
  for (const std::uint8_t b : nal) {
    if (zeros >= 2 && b == 3) {
      zeros = 0;
      continue;
    }
    zeros = b == 0 ? zeros + 1 : 0;
    out.push_back(b);
  }
  return out;
}

// An unsigned Exp-Golomb number, ue(v), from the start of `bits`.
std::optional<int> read_ue(std::span<const std::uint8_t> bits) {
  const auto bit = [&](std::size_t i) { return (bits[i / 8] >> (7 - i % 8)) & 1; };
  const std::size_t total = bits.size() * 8;
  std::size_t zeros = 0;
  while (zeros < total && bit(zeros) == 0) ++zeros;
  if (zeros > 30 || 2 * zeros + 1 > total) return std::nullopt;
  int value = 0;
  for (std::size_t i = zeros + 1; i <= 2 * zeros; ++i) value = value << 1 | bit(i);
  return (1 << zeros) - 1 + value;
}

// An SEI field coded as 0xFF bytes plus a last byte (payload type and size).
std::optional<std::size_t> read_sum(std::span<const std::uint8_t> rbsp, std::size_t& at) {
  std::size_t sum = 0;
  while (at < rbsp.size() && rbsp[at] == 0xFF) sum += 255, ++at;
  if (at >= rbsp.size()) return std::nullopt;
  return sum + rbsp[at++];
}

}  // namespace

bool contains(std::span<const std::uint8_t> unit, int type) {
  const auto units = split_annex_b(unit);
  return std::any_of(units.begin(), units.end(), [type](auto nal) { return type_of(nal) == type; });
}

std::optional<int> recovery_frame_count(std::span<const std::uint8_t> nal) {
  if (type_of(nal) != nal_type::sei) return std::nullopt;
  const std::vector<std::uint8_t> rbsp = unescape(nal.subspan(1));
  constexpr std::size_t kRecoveryPoint = 6;  // payloadType of recovery_point()
  std::size_t at = 0;
  while (at < rbsp.size() && rbsp[at] != 0x80) {  // 0x80: the RBSP's stop bit
    const auto type = read_sum(rbsp, at);
    const auto size = type ? read_sum(rbsp, at) : std::nullopt;
    if (!size || *size > rbsp.size() - at) return std::nullopt;
    if (*type == kRecoveryPoint) return read_ue(std::span(rbsp).subspan(at, *size));
    at += *size;
  }
  return std::nullopt;
}

bool RecoveryGate::admit(std::span<const std::uint8_t> unit, bool damaged) {
  if (damaged) {  // the picture has a hole until a refresh that begins after it
    open_ = false;
    remaining_.reset();
    if (since_parameters_) since_parameters_ = 0;
    return false;
  }
  if (open_) return true;
  if (remaining_) --*remaining_;
  if (since_parameters_) ++*since_parameters_;
  for (const auto nal : split_annex_b(unit)) {
    if (type_of(nal) == nal_type::idr_slice) return open_ = true;
    if (type_of(nal) == nal_type::sps && !since_parameters_) since_parameters_ = 0;
    // A wave announced while waiting for another: the sooner end counts.
    if (const auto count = recovery_frame_count(nal)) remaining_ = std::min(remaining_.value_or(*count), *count);
  }
  open_ = (remaining_ && *remaining_ <= 0) || (since_parameters_ && *since_parameters_ >= fallback_);
  return open_;
}

}  // namespace semvtr::bebop::detail
