#pragma once
// RTP (RFC 3550) carrying H.264 (RFC 6184), as the Bebop 2 streams its video (fact sheet §14):
// payload type 96, 90 kHz clock, single NAL units, STAP-A (24) and FU-A (28).

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "semvtr/drone/bebop/frame.hpp"

namespace semvtr::bebop {

inline constexpr std::uint8_t kRtpPayloadType = 96;
inline constexpr std::uint32_t kRtpClockHz = 90000;
inline constexpr std::uint32_t kBebopSsrc = 0x41525353;  // "ARSS"

struct RtpPacket {
  bool marker = false;  // last packet of an access unit
  std::uint8_t payload_type = 0;
  std::uint16_t seq = 0;
  std::uint32_t timestamp = 0;
  std::uint32_t ssrc = 0;
  std::span<const std::uint8_t> payload;  // points into the datagram
};

// Parses an RTP datagram (CSRCs, header extension and padding skipped); empty when malformed.
std::optional<RtpPacket> parse_rtp(std::span<const std::uint8_t> datagram);

// Splits one Annex-B access unit (start-code separated NAL units) into RTP datagrams: a NAL
// unit that fits goes alone, a larger one as FU-A fragments; the last datagram has the marker.
// `seq` is the next RTP sequence number and is advanced.
std::vector<Bytes> packetize_h264(std::span<const std::uint8_t> access_unit, std::uint16_t& seq,
                                  std::uint32_t timestamp, std::uint32_t ssrc, std::size_t max_payload = 1400);

// The NAL units of an Annex-B byte stream, without their start codes.
std::vector<std::span<const std::uint8_t>> split_annex_b(std::span<const std::uint8_t> stream);

// Puts RTP datagrams back in sequence order. A datagram ahead of the next expected one is held;
// once more than `window` are held the missing ones are given up for lost. Late and duplicate
// datagrams are dropped.
class RtpReorderBuffer {
 public:
  explicit RtpReorderBuffer(std::size_t window = 16) : window_(window) {}
  // Takes one datagram with its RTP sequence number; returns those now in order.
  std::vector<Bytes> push(std::uint16_t seq, Bytes datagram);

 private:
  void drain(std::vector<Bytes>& out);
  std::size_t window_;
  std::optional<std::uint16_t> next_;
  std::map<std::uint16_t, Bytes> held_;
};

// An RTCP receiver report (RFC 3550 §6.4.2, PT 201) with one report block about `source`.
struct ReceptionReport {
  std::uint32_t source_ssrc = 0;
  std::uint8_t fraction_lost = 0;          // since the last report, in 1/256
  std::int32_t cumulative_lost = 0;        // 24-bit signed on the wire
  std::uint32_t extended_highest_seq = 0;  // cycles << 16 | highest seq
  std::uint32_t jitter = 0;                // in RTP clock units
};
Bytes rtcp_receiver_report(std::uint32_t our_ssrc, const ReceptionReport& report);

// Reassembles access units (Annex-B) from RTP packets given in arrival order. A lost packet
// (sequence gap) drops the fragmented NAL unit it belonged to and marks the unit damaged; the
// decoder waits for the next refresh (RecoveryGate).
class H264Depacketizer {
 public:
  // Returns a complete access unit when `packet` ends one (marker bit, or a new timestamp).
  std::optional<Bytes> push(const RtpPacket& packet);
  // The unit push() last returned may lack packets: a gap fell within it, or at its start, or it
  // ended without its marker. A gap between two units marks the later (a whole unit may be lost).
  bool damaged() const { return returned_damaged_; }
  std::uint64_t lost_packets() const { return lost_; }

 private:
  void append_nal(std::span<const std::uint8_t> nal);
  std::optional<Bytes> finish();

  Bytes unit_;
  std::optional<std::uint16_t> last_seq_;
  std::optional<std::uint32_t> timestamp_;
  bool in_fragment_ = false;
  bool unit_damaged_ = false, returned_damaged_ = false;
  std::uint64_t lost_ = 0;
};

}  // namespace semvtr::bebop
