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
  // Decodes one Annex-B access unit; a BGR picture when one is complete and whole: nothing
  // until the first IDR or the end of the first intra refresh (RecoveryGate), so that no
  // half-grey picture reaches the detector. Corrupt input gives nothing. `damaged`: packets of
  // the unit were lost (H264Depacketizer::damaged): nothing again until the next refresh.
  std::optional<cv::Mat> decode(std::span<const std::uint8_t> access_unit, bool damaged = false);
  bool synchronised() const;  // a whole picture has been seen since the start (or restart)
  void restart();             // a new stream: forget the pictures, wait for a whole one

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class H264Encoder {
 public:
  struct Config {
    int width = 0, height = 0, fps = 30;
    int key_interval = 30;  // pictures from one key frame (or refresh wave start) to the next
    // x264's periodic intra refresh, as the Bebop streams: one IDR at the start, then waves of
    // intra macroblock columns announced by recovery point SEIs; else an IDR every interval.
    bool intra_refresh = false;
  };
  // Low-latency settings; SPS/PPS before every key frame or refresh wave.
  explicit H264Encoder(const Config& config);
  ~H264Encoder();
  // One BGR picture of the configured size in, one Annex-B access unit out (empty while the
  // encoder buffers, which the low-latency settings avoid).
  Bytes encode(const cv::Mat& bgr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semvtr::bebop::detail
