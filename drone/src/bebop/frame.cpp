#include "semvtr/drone/bebop/frame.hpp"

namespace semvtr::bebop {

void append_frame(Bytes& datagram, const NetFrame& frame) {
  const auto size = static_cast<std::uint32_t>(kFrameHeaderSize + frame.payload.size());
  datagram.push_back(static_cast<std::uint8_t>(frame.type));
  datagram.push_back(frame.buffer);
  datagram.push_back(frame.seq);
  for (int shift = 0; shift < 32; shift += 8) datagram.push_back(static_cast<std::uint8_t>(size >> shift));
  datagram.insert(datagram.end(), frame.payload.begin(), frame.payload.end());
}

Bytes encode_frame(const NetFrame& frame) {
  Bytes out;
  out.reserve(kFrameHeaderSize + frame.payload.size());
  append_frame(out, frame);
  return out;
}

DecodedDatagram decode_datagram(std::span<const std::uint8_t> datagram) {
  DecodedDatagram out;
  std::size_t at = 0;
  while (at < datagram.size()) {
    const std::size_t left = datagram.size() - at;
    if (left < kFrameHeaderSize) {
      out.error = "truncated frame header (" + std::to_string(left) + " bytes)";
      break;
    }
    const auto* h = datagram.data() + at;
    const std::uint32_t size =
        std::uint32_t{h[3]} | std::uint32_t{h[4]} << 8 | std::uint32_t{h[5]} << 16 | std::uint32_t{h[6]} << 24;
    if (size < kFrameHeaderSize || size > left) {
      out.error = "bad frame size " + std::to_string(size) + " with " + std::to_string(left) + " bytes left";
      break;
    }
    if (h[0] < 1 || h[0] > 4) {  // its size still says where the next frame starts
      ++out.unknown_type_frames;
      at += size;
      continue;
    }
    NetFrame f;
    f.type = static_cast<DataType>(h[0]);
    f.buffer = h[1];
    f.seq = h[2];
    f.payload.assign(h + kFrameHeaderSize, h + size);
    out.frames.push_back(std::move(f));
    at += size;
  }
  return out;
}

bool SequenceFilter::accept(std::uint8_t seq) {
  if (!last_) {
    last_ = seq;
    return true;
  }
  int delta = int{seq} - int{*last_};
  if (delta < -10) delta += 256;
  if (delta <= 0) return false;
  last_ = seq;
  return true;
}

}  // namespace semvtr::bebop
