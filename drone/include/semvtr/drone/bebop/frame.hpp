#pragma once
// ARNetworkAL framing, the transport layer of Parrot's ARSDK3 (fact sheet §4-§7):
// a UDP datagram carries one or more frames, each a 7-byte header and a payload.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace semvtr::bebop {

using Bytes = std::vector<std::uint8_t>;

enum class DataType : std::uint8_t {
  ack = 1,               // payload: the one sequence number acknowledged
  data = 2,              // no acknowledgement expected
  data_low_latency = 3,  // like data, higher priority (legacy video only)
  data_with_ack = 4,     // the receiver must answer with an ack frame
};

// The Bebop 2 buffer ids (fact sheet §6). c2d = controller to drone, d2c = drone to controller.
namespace buffer_id {
inline constexpr std::uint8_t ping = 0;
inline constexpr std::uint8_t pong = 1;
inline constexpr std::uint8_t c2d_non_ack = 10;    // PCMD, camera orientation
inline constexpr std::uint8_t c2d_ack = 11;        // almost every command
inline constexpr std::uint8_t c2d_emergency = 12;  // Emergency, retried until acknowledged
inline constexpr std::uint8_t d2c_event = 126;     // acked events (flying state, alerts ...)
inline constexpr std::uint8_t d2c_navdata = 127;   // periodic events (attitude, battery ...)
// Acks of data buffer n travel on buffer n + 128.
constexpr std::uint8_t ack_of(std::uint8_t data_buffer) { return static_cast<std::uint8_t>(data_buffer + 128); }
}  // namespace buffer_id

inline constexpr std::size_t kFrameHeaderSize = 7;

struct NetFrame {
  DataType type = DataType::data;
  std::uint8_t buffer = 0;
  std::uint8_t seq = 0;
  Bytes payload;
  bool operator==(const NetFrame&) const = default;
};

// Appends the frame's bytes (header with the size field counting the header, then payload).
void append_frame(Bytes& datagram, const NetFrame& frame);
Bytes encode_frame(const NetFrame& frame);

struct DecodedDatagram {
  std::vector<NetFrame> frames;  // every well-formed frame, in order
  std::string error;             // empty, or why the rest of the datagram was discarded
  int unknown_type_frames = 0;   // frames of an unknown data type, skipped
};
// Splits a datagram into its frames; a truncated or malformed tail is reported, never read past.
// A frame of an unknown data type is skipped by its size, as ARNETWORK_Receiver does (it logs
// the type and reads on), so the frames after it still arrive.
DecodedDatagram decode_datagram(std::span<const std::uint8_t> datagram);

// The receiver's duplicate/old filter of libARNetwork (fact sheet §7): the first frame is new;
// then delta = seq - last (plus 256 when below -10); > 0 new, 0 retransmission, -10..-1 old.
class SequenceFilter {
 public:
  // True when the frame is new (and remembers its seq), false for a duplicate or old frame.
  bool accept(std::uint8_t seq);

 private:
  std::optional<std::uint8_t> last_;
};

}  // namespace semvtr::bebop
