#include "semvtr/drone/bebop/rtp.hpp"

#include <algorithm>

namespace semvtr::bebop {
namespace {

constexpr std::uint8_t kStapA = 24, kFuA = 28;
constexpr std::uint8_t kStartCode[] = {0, 0, 0, 1};

void put16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v >> 8));
  b.push_back(static_cast<std::uint8_t>(v));
}
void put32(Bytes& b, std::uint32_t v) {
  put16(b, static_cast<std::uint16_t>(v >> 16));
  put16(b, static_cast<std::uint16_t>(v));
}

Bytes rtp_header(bool marker, std::uint16_t seq, std::uint32_t timestamp, std::uint32_t ssrc) {
  Bytes b;
  b.push_back(0x80);  // version 2, no padding, no extension, no CSRC
  b.push_back(static_cast<std::uint8_t>((marker ? 0x80 : 0) | kRtpPayloadType));
  put16(b, seq);
  put32(b, timestamp);
  put32(b, ssrc);
  return b;
}

}  // namespace

std::optional<RtpPacket> parse_rtp(std::span<const std::uint8_t> d) {
  if (d.size() < 12 || (d[0] >> 6) != 2) return std::nullopt;
  RtpPacket p;
  p.marker = (d[1] & 0x80) != 0;
  p.payload_type = d[1] & 0x7F;
  p.seq = static_cast<std::uint16_t>(d[2] << 8 | d[3]);
  p.timestamp = std::uint32_t{d[4]} << 24 | std::uint32_t{d[5]} << 16 | std::uint32_t{d[6]} << 8 | d[7];
  p.ssrc = std::uint32_t{d[8]} << 24 | std::uint32_t{d[9]} << 16 | std::uint32_t{d[10]} << 8 | d[11];
  std::size_t at = 12 + 4 * std::size_t{static_cast<std::uint8_t>(d[0] & 0x0F)};
  if ((d[0] & 0x10) != 0) {  // header extension: Parrot puts frame metadata there
    if (d.size() < at + 4) return std::nullopt;
    at += 4 + 4 * std::size_t{static_cast<std::uint16_t>(d[at + 2] << 8 | d[at + 3])};
  }
  std::size_t end = d.size();
  if ((d[0] & 0x20) != 0) {
    if (d.back() == 0 || d.back() > end) return std::nullopt;
    end -= d.back();
  }
  if (at > end) return std::nullopt;
  p.payload = d.subspan(at, end - at);
  return p;
}

std::vector<std::span<const std::uint8_t>> split_annex_b(std::span<const std::uint8_t> s) {
  std::vector<std::span<const std::uint8_t>> nals;
  std::size_t i = 0, start = s.size();
  const auto flush = [&](std::size_t end) {
    while (end > start && s[end - 1] == 0) --end;  // trailing zeros belong to the next start code
    if (start < end) nals.push_back(s.subspan(start, end - start));
  };
  while (i + 2 < s.size()) {
    if (s[i] == 0 && s[i + 1] == 0 && s[i + 2] == 1) {
      flush(i);
      i += 3;
      start = i;
    } else {
      ++i;
    }
  }
  flush(s.size());
  return nals;
}

std::vector<Bytes> packetize_h264(std::span<const std::uint8_t> access_unit, std::uint16_t& seq,
                                  std::uint32_t timestamp, std::uint32_t ssrc, std::size_t max_payload) {
  std::vector<Bytes> out;
  const auto nals = split_annex_b(access_unit);
  for (std::size_t n = 0; n < nals.size(); ++n) {
    const auto nal = nals[n];
    const bool last_nal = n + 1 == nals.size();
    if (nal.size() <= max_payload) {
      Bytes b = rtp_header(last_nal, seq++, timestamp, ssrc);
      b.insert(b.end(), nal.begin(), nal.end());
      out.push_back(std::move(b));
      continue;
    }
    const std::uint8_t indicator = static_cast<std::uint8_t>((nal[0] & 0xE0) | kFuA);
    const std::uint8_t type = nal[0] & 0x1F;
    const std::size_t chunk = max_payload - 2;
    for (std::size_t at = 1; at < nal.size(); at += chunk) {
      const std::size_t len = std::min(chunk, nal.size() - at);
      const bool first = at == 1, last = at + len == nal.size();
      Bytes b = rtp_header(last && last_nal, seq++, timestamp, ssrc);
      b.push_back(indicator);
      b.push_back(static_cast<std::uint8_t>((first ? 0x80 : 0) | (last ? 0x40 : 0) | type));
      b.insert(b.end(), nal.begin() + static_cast<std::ptrdiff_t>(at),
               nal.begin() + static_cast<std::ptrdiff_t>(at + len));
      out.push_back(std::move(b));
    }
  }
  return out;
}

std::vector<Bytes> RtpReorderBuffer::push(std::uint16_t seq, Bytes datagram) {
  std::vector<Bytes> out;
  if (!next_) next_ = seq;
  const auto behind = static_cast<std::int16_t>(seq - *next_);
  if (behind < -1000) {  // far behind: the sender restarted its numbering
    held_.clear();
    next_ = seq;
  } else if (behind < 0) {
    return out;  // late or duplicate
  }
  held_.emplace(seq, std::move(datagram));
  drain(out);
  if (held_.size() > window_) {  // the gap will not fill: skip to the oldest datagram held
    auto oldest = held_.begin();
    for (auto it = held_.begin(); it != held_.end(); ++it)
      if (static_cast<std::uint16_t>(it->first - *next_) < static_cast<std::uint16_t>(oldest->first - *next_))
        oldest = it;
    next_ = oldest->first;
    drain(out);
  }
  return out;
}

void RtpReorderBuffer::drain(std::vector<Bytes>& out) {
  for (auto it = held_.find(*next_); it != held_.end(); it = held_.find(*next_)) {
    out.push_back(std::move(it->second));
    held_.erase(it);
    ++*next_;
  }
}

Bytes rtcp_receiver_report(std::uint32_t our_ssrc, const ReceptionReport& r) {
  Bytes b;
  b.push_back(0x81);  // version 2, one report block
  b.push_back(201);
  put16(b, 7);  // length in 32-bit words minus one
  put32(b, our_ssrc);
  put32(b, r.source_ssrc);
  b.push_back(r.fraction_lost);
  const auto lost = static_cast<std::uint32_t>(std::clamp(r.cumulative_lost, -0x800000, 0x7FFFFF));
  b.push_back(static_cast<std::uint8_t>(lost >> 16));
  put16(b, static_cast<std::uint16_t>(lost));
  put32(b, r.extended_highest_seq);
  put32(b, r.jitter);
  put32(b, 0);  // no sender report received: LSR and DLSR are 0
  put32(b, 0);
  return b;
}

void H264Depacketizer::append_nal(std::span<const std::uint8_t> nal) {
  unit_.insert(unit_.end(), std::begin(kStartCode), std::end(kStartCode));
  unit_.insert(unit_.end(), nal.begin(), nal.end());
}

std::optional<Bytes> H264Depacketizer::finish() {
  in_fragment_ = false;
  if (unit_.empty()) return std::nullopt;  // nothing of it came: its damage passes to the next
  unit_damaged_ = false;
  Bytes out = std::move(unit_);
  unit_.clear();
  return out;
}

std::optional<Bytes> H264Depacketizer::push(const RtpPacket& p) {
  std::optional<Bytes> done;
  bool done_damaged = unit_damaged_;
  if (timestamp_ && *timestamp_ != p.timestamp) done = finish();  // the marker was lost
  timestamp_ = p.timestamp;
  if (last_seq_ && static_cast<std::uint16_t>(*last_seq_ + 1) != p.seq) {
    lost_ += static_cast<std::uint16_t>(p.seq - *last_seq_ - 1);
    done_damaged = true;  // an unfinished unit lost its end, and this one perhaps its start
    unit_damaged_ = true;
    if (in_fragment_) {  // the fragmented NAL unit is incomplete: drop what we have of it
      const auto nals = split_annex_b(unit_);
      Bytes kept;
      for (std::size_t i = 0; i + 1 < nals.size(); ++i) {
        kept.insert(kept.end(), std::begin(kStartCode), std::end(kStartCode));
        kept.insert(kept.end(), nals[i].begin(), nals[i].end());
      }
      unit_ = std::move(kept);
      in_fragment_ = false;
    }
  }
  last_seq_ = p.seq;
  const auto pl = p.payload;
  if (pl.empty()) return done;
  const std::uint8_t type = pl[0] & 0x1F;
  if (type >= 1 && type <= 23) {
    append_nal(pl);
  } else if (type == kStapA) {
    for (std::size_t at = 1; at + 2 <= pl.size();) {
      const std::size_t len = static_cast<std::size_t>(pl[at] << 8 | pl[at + 1]);
      at += 2;
      if (at + len > pl.size()) break;
      if (len > 0) append_nal(pl.subspan(at, len));  // an empty NAL unit would be a bare start code
      at += len;
    }
  } else if (type == kFuA && pl.size() >= 2) {
    const bool start = (pl[1] & 0x80) != 0, end = (pl[1] & 0x40) != 0;
    if (start) {
      const std::uint8_t header = static_cast<std::uint8_t>((pl[0] & 0xE0) | (pl[1] & 0x1F));
      append_nal(std::span(&header, 1));
      in_fragment_ = true;
    }
    if (in_fragment_) unit_.insert(unit_.end(), pl.begin() + 2, pl.end());
    if (end) in_fragment_ = false;
  }
  if (p.marker) {  // when an older unit also ended here (lost marker) the newest wins
    timestamp_.reset();
    returned_damaged_ = unit_damaged_;
    return finish();
  }
  if (done) returned_damaged_ = done_damaged;
  return done;
}

}  // namespace semvtr::bebop
