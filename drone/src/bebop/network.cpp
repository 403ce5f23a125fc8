#include "semvtr/drone/bebop/network.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace semvtr::bebop {
namespace {

using namespace buffer_id;

Bytes timespec_bytes(NetworkEndpoint::Clock::time_point now) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch());
  const auto s = static_cast<std::uint32_t>(ns.count() / 1'000'000'000);
  const auto n = static_cast<std::uint32_t>(ns.count() % 1'000'000'000);
  Bytes b;
  for (std::uint32_t v : {s, n})
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  return b;
}

std::optional<NetworkEndpoint::Clock::time_point> timespec_time(const Bytes& b) {
  if (b.size() != 8) return std::nullopt;
  const auto u32 = [&](int at) {
    return std::uint32_t{b[at]} | std::uint32_t{b[at + 1]} << 8 | std::uint32_t{b[at + 2]} << 16 |
           std::uint32_t{b[at + 3]} << 24;
  };
  const std::chrono::nanoseconds ns(std::int64_t{u32(0)} * 1'000'000'000 + u32(4));
  return NetworkEndpoint::Clock::time_point(std::chrono::duration_cast<NetworkEndpoint::Clock::duration>(ns));
}

std::vector<OutputBuffer> with_pings(std::vector<OutputBuffer> v) {
  v.push_back({ping, DataType::data, {}, 0, 1});
  v.push_back({pong, DataType::data, {}, 0, 1});
  return v;
}

}  // namespace

std::vector<OutputBuffer> controller_outputs(std::chrono::milliseconds ack_timeout, int retries) {
  return with_pings({{c2d_non_ack, DataType::data, {}, 0, 6},
                     {c2d_ack, DataType::data_with_ack, ack_timeout, retries, 100},
                     {c2d_emergency, DataType::data_with_ack, ack_timeout, -1, 4}});
}

std::vector<OutputBuffer> drone_outputs(std::chrono::milliseconds ack_timeout, int retries) {
  return with_pings(
      {{d2c_navdata, DataType::data, {}, 0, 20}, {d2c_event, DataType::data_with_ack, ack_timeout, retries, 100}});
}

std::vector<std::uint8_t> drone_inputs() { return {c2d_non_ack, c2d_ack, c2d_emergency}; }

NetworkEndpoint::NetworkEndpoint(std::vector<OutputBuffer> outputs, std::vector<std::uint8_t> inputs)
    : inputs_(std::move(inputs)) {
  for (auto& o : outputs) outputs_[o.id].config = o;
}

void NetworkEndpoint::send(std::uint8_t buffer, Bytes payload, bool retry_forever) {
  auto it = outputs_.find(buffer);
  if (it == outputs_.end()) throw std::invalid_argument("no output buffer " + std::to_string(buffer));
  Output& out = it->second;
  // A full queue drops its oldest message, as the Bebop's overwrite buffers do.
  if (out.queue.size() >= out.config.queue_limit) out.queue.pop_front();
  out.queue.push_back({std::move(payload), retry_forever});
}

void NetworkEndpoint::ping(Clock::time_point now) { send(buffer_id::ping, timespec_bytes(now)); }

NetFrame NetworkEndpoint::next_frame(Output& out, DataType type, Bytes payload) {
  ++out.seq;  // incremented before each new frame: the first carries seq 1
  return NetFrame{type, out.config.id, out.seq, std::move(payload)};
}

void NetworkEndpoint::handle_ack(const NetFrame& ack) {
  if (ack.buffer < 128 || ack.payload.size() != 1) return;
  auto it = outputs_.find(static_cast<std::uint8_t>(ack.buffer - 128));
  if (it == outputs_.end()) return;
  auto& in_flight = it->second.in_flight;
  if (in_flight && in_flight->frame.seq == ack.payload[0]) {
    in_flight.reset();
    ++stats_.acknowledged;
  }
}

std::vector<NetFrame> NetworkEndpoint::receive(std::span<const std::uint8_t> datagram, Clock::time_point now) {
  DecodedDatagram d = decode_datagram(datagram);
  if (!d.error.empty()) ++stats_.malformed;
  stats_.unknown_type_frames += static_cast<std::uint64_t>(d.unknown_type_frames);
  std::vector<NetFrame> fresh;
  for (auto& f : d.frames) {
    ++stats_.frames_received;
    last_receive_ = now;
    if (f.type == DataType::ack) {
      handle_ack(f);
      continue;
    }
    // Pings and pongs go by their buffer id, before any sequence filter (ARNETWORK_Receiver).
    if (f.buffer == buffer_id::ping) {
      ++stats_.pings_received;
      control_.push_back(next_frame(outputs_.at(buffer_id::pong), DataType::data, f.payload));
      continue;
    }
    if (f.buffer == buffer_id::pong) {
      ++stats_.pongs_received;
      if (auto sent = timespec_time(f.payload); sent && *sent <= now)
        stats_.last_round_trip = std::chrono::duration_cast<std::chrono::microseconds>(now - *sent);
      continue;
    }
    if (!inputs_.empty() && std::find(inputs_.begin(), inputs_.end(), f.buffer) == inputs_.end()) {
      ++stats_.foreign_frames;
      continue;
    }
    if (f.type == DataType::data_with_ack) {  // acked even when it is a duplicate
      const std::uint8_t ack_id = ack_of(f.buffer);
      control_.push_back({DataType::ack, ack_id, ++ack_seq_[ack_id], Bytes{f.seq}});
    }
    if (!filters_[f.buffer].accept(f.seq)) {
      ++stats_.duplicates_dropped;
      continue;
    }
    fresh.push_back(std::move(f));
  }
  return fresh;
}

void NetworkEndpoint::due_frames(Output& out, Clock::time_point now, std::vector<NetFrame>& due) {
  if (out.config.type != DataType::data_with_ack) {
    for (auto& q : out.queue) due.push_back(next_frame(out, out.config.type, std::move(q.payload)));
    out.queue.clear();
    return;
  }
  if (out.in_flight) {
    InFlight& f = *out.in_flight;
    if (now - f.sent_at < out.config.ack_timeout) return;
    const bool forever = f.retry_forever || out.config.retries < 0;
    if (forever || f.resends < out.config.retries) {
      ++f.resends;
      f.sent_at = now;
      ++stats_.retransmissions;
      due.push_back(f.frame);
      return;
    }
    ++stats_.given_up;
    out.in_flight.reset();
  }
  if (out.queue.empty()) return;
  Queued q = std::move(out.queue.front());
  out.queue.pop_front();
  out.in_flight = InFlight{next_frame(out, DataType::data_with_ack, std::move(q.payload)), now, 0, q.retry_forever};
  due.push_back(out.in_flight->frame);
}

std::vector<Bytes> NetworkEndpoint::flush(Clock::time_point now, std::size_t max_datagram) {
  std::vector<NetFrame> due = std::move(control_);
  control_.clear();
  // Emergency first: it must get through whatever else is queued.
  if (auto it = outputs_.find(buffer_id::c2d_emergency); it != outputs_.end()) due_frames(it->second, now, due);
  for (auto& [id, out] : outputs_)
    if (id != buffer_id::c2d_emergency) due_frames(out, now, due);
  std::vector<Bytes> datagrams;
  for (const auto& f : due) {
    const std::size_t size = kFrameHeaderSize + f.payload.size();
    if (datagrams.empty() || datagrams.back().size() + size > max_datagram) datagrams.emplace_back();
    append_frame(datagrams.back(), f);
    ++stats_.frames_sent;
  }
  return datagrams;
}

bool NetworkEndpoint::idle() const {
  if (!control_.empty()) return false;
  for (const auto& [id, out] : outputs_)
    if (!out.queue.empty() || out.in_flight) return false;
  return true;
}

}  // namespace semvtr::bebop
