#pragma once
// Just enough H.264 bitstream reading to know when a decoded picture is whole: NAL unit types
// and the recovery point SEI (ITU-T H.264 D.1.8) that announces the end of an intra refresh.

#include <cstdint>
#include <optional>
#include <span>

namespace semvtr::bebop::detail {

namespace nal_type {
constexpr int slice = 1, idr_slice = 5, sei = 6, sps = 7, pps = 8;
}

// Of a NAL unit as split_annex_b (rtp.hpp) gives it, from its header byte on.
inline int type_of(std::span<const std::uint8_t> nal) { return nal.empty() ? -1 : nal[0] & 0x1F; }
bool contains(std::span<const std::uint8_t> access_unit, int type);  // a NAL unit of that type

// recovery_frame_cnt of the recovery point message in an SEI NAL unit; none when it has none
// (or is damaged).
std::optional<int> recovery_frame_count(std::span<const std::uint8_t> sei_nal);

// Decides, access unit by access unit in decoding order, whether the decoder's picture is whole:
// from an IDR on, or from the recovery point, recovery_frame_cnt pictures after the SEI that
// announced it. Before that the picture still has grey parts. A stream that announces neither
// (the drone's is not confirmed) is shown `fallback_units` pictures after its first SPS, by when
// any refresh of a shorter period has passed. A damaged unit (packets of it lost) closes the gate
// again: its IDR or recovery point does not count, the next ones do (the fallback counts anew).
class RecoveryGate {
 public:
  explicit RecoveryGate(int fallback_units = kFallbackUnits) : fallback_(fallback_units) {}
  // True: this unit's picture is whole.
  bool admit(std::span<const std::uint8_t> access_unit, bool damaged = false);
  bool open() const { return open_; }
  void reset() { *this = RecoveryGate(fallback_); }  // a new stream: wait again

  static constexpr int kFallbackUnits = 150;  // 5 s at the Bebop's 30 pictures a second

 private:
  int fallback_;
  bool open_ = false;
  std::optional<int> remaining_;         // units until the announced recovery point
  std::optional<int> since_parameters_;  // units since the first SPS
};

}  // namespace semvtr::bebop::detail
