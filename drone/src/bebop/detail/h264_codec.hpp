#pragma once
// H.264 through libavcodec: the fake Bebop encodes the simulator's pictures, the driver decodes
// the stream. FFmpeg headers stay in h264_codec.cpp.

#include <memory>
#include <optional>

#include <opencv2/core/mat.hpp>

#include "semvtr/drone/bebop/frame.hpp"

namespace semvtr::bebop::detail {

class H264Decoder {
 public:
  H264Decoder();  // throws BebopError when libavcodec has no H.264 decoder
  ~H264Decoder();
  // Decodes one Annex-B access unit; a BGR picture when one is complete. Corrupt input gives
  // nothing (the decoder recovers at the next key frame).
  std::optional<cv::Mat> decode(std::span<const std::uint8_t> access_unit);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class H264Encoder {
 public:
  // Low-latency settings, a key frame (with SPS/PPS) every `keyframe_interval` pictures.
  H264Encoder(int width, int height, int fps, int keyframe_interval);
  ~H264Encoder();
  // One BGR picture of the configured size in, one Annex-B access unit out (empty while the
  // encoder buffers, which the low-latency settings avoid).
  Bytes encode(const cv::Mat& bgr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semvtr::bebop::detail
