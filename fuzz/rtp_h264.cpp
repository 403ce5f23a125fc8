// The video path of the Bebop link (rtp.hpp) on datagrams from the fuzz input: parse_rtp, the
// reorder buffer and the H.264 depacketizer, as video_receiver.cpp chains them, and the recovery
// point reading of the decoder's gate (h264_nal.hpp). Every access unit out is Annex-B; and an
// access unit packetized and depacketized again keeps its NAL units.

#include "bebop/detail/h264_nal.hpp"
#include "fuzz_support.hpp"
#include "semvtr/drone/bebop/rtp.hpp"

namespace {

using namespace semvtr::bebop;
using NalList = std::vector<Bytes>;

constexpr std::uint8_t kStartCode[] = {0, 0, 0, 1};

NalList nal_units(std::span<const std::uint8_t> stream) {
  NalList out;
  for (const auto nal : split_annex_b(stream)) {
    FUZZ_CHECK(!nal.empty() && nal.back() != 0);
    out.emplace_back(nal.begin(), nal.end());
  }
  return out;
}

void check_access_unit(const Bytes& unit, semvtr::bebop::detail::RecoveryGate& gate) {
  FUZZ_CHECK(unit.size() > sizeof kStartCode);
  FUZZ_CHECK(std::equal(std::begin(kStartCode), std::end(kStartCode), unit.begin()));
  for (const auto nal : split_annex_b(unit))
    if (const auto count = semvtr::bebop::detail::recovery_frame_count(nal)) FUZZ_CHECK(*count >= 0);
  const bool was_open = gate.open();
  FUZZ_CHECK(gate.admit(unit) == gate.open());
  FUZZ_CHECK(!was_open || gate.open());  // once whole, the stream stays shown
}

// Chunks of the input as received datagrams, through reordering and depacketization.
void check_receive(semvtr::fuzz::Input& in) {
  RtpReorderBuffer reorder(in.u8() % 32 + 1);
  H264Depacketizer depacketizer;
  semvtr::bebop::detail::RecoveryGate gate(4);  // a short fallback, so that it is reached
  std::uint64_t lost = 0;
  for (int i = 0; i < 64 && !in.empty(); ++i) {
    const auto bytes = in.chunk();
    const auto first = parse_rtp(bytes);
    if (!first) continue;
    FUZZ_CHECK(first->payload.data() >= bytes.data() &&
               first->payload.data() + first->payload.size() <= bytes.data() + bytes.size());
    for (const Bytes& datagram : reorder.push(first->seq, Bytes(bytes.begin(), bytes.end()))) {
      const auto packet = parse_rtp(datagram);
      FUZZ_CHECK(packet.has_value());
      if (auto unit = depacketizer.push(*packet)) check_access_unit(*unit, gate);
      FUZZ_CHECK(depacketizer.lost_packets() >= lost);
      lost = depacketizer.lost_packets();
    }
  }
}

// NAL unit types the depacketizer passes through alone (1..23); others are RTP's own.
bool plain_nal_units(const NalList& nals) {
  return std::all_of(nals.begin(), nals.end(),
                     [](const Bytes& n) { return (n[0] & 0x1F) >= 1 && (n[0] & 0x1F) <= 23; });
}

void check_round_trip(std::span<const std::uint8_t> unit, std::size_t max_payload) {
  const NalList nals = nal_units(unit);
  if (nals.empty() || !plain_nal_units(nals)) return;
  std::uint16_t seq = 65530;  // wraps around inside the unit
  H264Depacketizer depacketizer;
  std::optional<Bytes> out;
  for (const Bytes& datagram : packetize_h264(unit, seq, 1234, kBebopSsrc, max_payload)) {
    FUZZ_CHECK(!out);  // only the last datagram completes the unit
    out = depacketizer.push(*parse_rtp(datagram));
  }
  FUZZ_CHECK(out.has_value());
  FUZZ_CHECK(nal_units(*out) == nals);
  FUZZ_CHECK(depacketizer.lost_packets() == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  semvtr::fuzz::Input in(data, size);
  const std::size_t max_payload = 3 + in.u8();
  check_round_trip(in.chunk(), max_payload);
  check_receive(in);
  return 0;
}
