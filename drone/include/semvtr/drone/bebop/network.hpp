#pragma once
// One side of an ARNetwork conversation, without any I/O (fact sheet §6, §7, §13): per-buffer
// sequence numbers, acked buffers with one frame in flight and retransmission, duplicate
// suppression, automatic acks and pongs, and pings. The controller and the fake drone each own
// one; their I/O loops feed it datagrams and send what flush() returns.

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "semvtr/drone/bebop/frame.hpp"

namespace semvtr::bebop {

// How one output buffer sends.
struct OutputBuffer {
  std::uint8_t id = 0;
  DataType type = DataType::data;
  std::chrono::milliseconds ack_timeout{150};  // data_with_ack: resend after this long
  int retries = 5;                             // resends before giving up; -1 = never give up
  std::size_t queue_limit = 100;               // queued messages; the oldest go first
};

// The Bebop 2 buffers each side sends on (fact sheet §6).
std::vector<OutputBuffer> controller_outputs(std::chrono::milliseconds ack_timeout, int retries);
std::vector<OutputBuffer> drone_outputs(std::chrono::milliseconds ack_timeout, int retries);
// The data buffers the drone reads (10, 11, 12): libARNetwork drops, without an ack, a data frame
// on a buffer it has no input for.
std::vector<std::uint8_t> drone_inputs();

struct NetworkStats {
  std::uint64_t frames_sent = 0, frames_received = 0;
  std::uint64_t retransmissions = 0;      // acked frames sent again
  std::uint64_t given_up = 0;             // acked frames dropped after their last retry
  std::uint64_t acknowledged = 0;         // acked frames confirmed by the peer
  std::uint64_t duplicates_dropped = 0;   // received frames the sequence filter rejected
  std::uint64_t malformed = 0;            // datagrams with a bad tail
  std::uint64_t unknown_type_frames = 0;  // frames of an unknown data type (skipped)
  std::uint64_t foreign_frames = 0;       // data frames on a buffer not read (dropped, unacked)
  std::uint64_t pings_received = 0, pongs_received = 0;
  std::optional<std::chrono::microseconds> last_round_trip;  // from our ping to its pong
};

class NetworkEndpoint {
 public:
  using Clock = std::chrono::steady_clock;

  // `inputs`: the data buffers read; empty reads data on every buffer.
  explicit NetworkEndpoint(std::vector<OutputBuffer> outputs, std::vector<std::uint8_t> inputs = {});

  // Queues a message on an output buffer (throws std::invalid_argument for an unknown id).
  // `retry_forever` keeps an acked message retrying past the buffer's retries (XML RETRY).
  void send(std::uint8_t buffer, Bytes payload, bool retry_forever = false);
  // Queues a ping on buffer 0 carrying `now` as a timespec (two u32, seconds and nanoseconds).
  void ping(Clock::time_point now);

  // Takes one received datagram: acks what needs acking, answers every ping (a repeated sequence
  // number too, as libARNetwork does), matches acks to what is in flight, and returns the new
  // data frames (pings, pongs, acks, duplicates and frames on buffers not read removed).
  std::vector<NetFrame> receive(std::span<const std::uint8_t> datagram, Clock::time_point now);

  // Everything due at `now` (acks, pongs, data, retransmissions), packed into datagrams of at
  // most `max_datagram` bytes (a frame larger than that goes alone).
  std::vector<Bytes> flush(Clock::time_point now, std::size_t max_datagram = 1400);

  // True when nothing waits to be sent or acknowledged.
  bool idle() const;
  std::optional<Clock::time_point> last_receive() const { return last_receive_; }
  const NetworkStats& stats() const { return stats_; }

 private:
  struct Queued {
    Bytes payload;
    bool retry_forever = false;
  };
  struct InFlight {
    NetFrame frame;
    Clock::time_point sent_at;
    int resends = 0;
    bool retry_forever = false;
  };
  struct Output {
    OutputBuffer config;
    std::uint8_t seq = 0;
    std::deque<Queued> queue;
    std::optional<InFlight> in_flight;
  };

  NetFrame next_frame(Output& out, DataType type, Bytes payload);
  void handle_ack(const NetFrame& ack);
  void due_frames(Output& out, Clock::time_point now, std::vector<NetFrame>& due);

  std::map<std::uint8_t, Output> outputs_;
  std::vector<std::uint8_t> inputs_;
  std::map<std::uint8_t, std::uint8_t> ack_seq_;    // our seq counter per ack buffer
  std::map<std::uint8_t, SequenceFilter> filters_;  // per received buffer
  std::vector<NetFrame> control_;                   // acks and pongs to send next
  std::optional<Clock::time_point> last_receive_;
  NetworkStats stats_;
};

}  // namespace semvtr::bebop
