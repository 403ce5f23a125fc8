// ARNetworkAL datagrams (frame.hpp) and the endpoint that receives them (network.hpp), as a
// controller and as a drone: whatever arrives, what the endpoint then sends is well-formed.

#include "fuzz_support.hpp"
#include "semvtr/drone/bebop/messages.hpp"
#include "semvtr/drone/bebop/network.hpp"

namespace {

using namespace semvtr::bebop;
using Clock = NetworkEndpoint::Clock;

// The frames decoded are the datagram's bytes, up to the malformed tail if there is one; a
// frame of unknown type is skipped, so then they are only shorter.
void check_reencodes(const DecodedDatagram& d, std::span<const std::uint8_t> datagram) {
  Bytes again;
  for (const NetFrame& f : d.frames) append_frame(again, f);
  FUZZ_CHECK(again.size() <= datagram.size());
  if (d.unknown_type_frames > 0) {
    FUZZ_CHECK(again.size() + kFrameHeaderSize * static_cast<std::size_t>(d.unknown_type_frames) <= datagram.size());
    return;
  }
  FUZZ_CHECK(std::equal(again.begin(), again.end(), datagram.begin()));
  FUZZ_CHECK(d.error.empty() == (again.size() == datagram.size()));
}

// `acked` is one of the side's acked buffers.
void check_receives(NetworkEndpoint side, std::uint8_t acked, std::span<const std::uint8_t> datagram) {
  const auto now = Clock::time_point(std::chrono::hours(1));
  // One message in flight, so that the fuzz datagram's acks have something to match.
  side.send(acked, msg::all_states());
  side.flush(now);
  for (const NetFrame& f : side.receive(datagram, now)) {
    FUZZ_CHECK(f.type != DataType::ack);
    FUZZ_CHECK(f.buffer != buffer_id::ping && f.buffer != buffer_id::pong);
  }
  const auto later = now + std::chrono::seconds(1);  // past every ack timeout: retransmits
  for (const Bytes& sent : side.flush(later, 64)) FUZZ_CHECK(decode_datagram(sent).error.empty());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> datagram(data, size);
  check_reencodes(decode_datagram(datagram), datagram);
  const std::chrono::milliseconds timeout(150);
  check_receives(NetworkEndpoint(controller_outputs(timeout, 5)), buffer_id::c2d_ack, datagram);
  check_receives(NetworkEndpoint(drone_outputs(timeout, 5)), buffer_id::d2c_event, datagram);
  return 0;
}
