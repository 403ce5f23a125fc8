#pragma once
// The video stream: camera frames with their detections drawn, JPEG-encoded into MJPEG parts
// and published to the hub's video channel, on a thread of its own so that the control loop never
// waits on the encoding. One slot, latest-wins: a frame offered while one waits replaces it.

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "detail/rate_gate.hpp"
#include "semvtr/core/types.hpp"
#include "semvtr/server/hub.hpp"

namespace semvtr::server::detail {

class VideoEncoder {
 public:
  struct Config {
    double fps = 10;        // frames published at most, per second
    int jpeg_quality = 70;  // 1..100
  };
  VideoEncoder(Hub& hub, Config config);
  ~VideoEncoder();  // stop()
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  void start();  // starts the encoding thread; idempotent
  void stop();   // a frame waiting is dropped; idempotent

  // From the control loop, never blocking on the encoding: kept only while someone watches the
  // video, at most `fps` a second. The image is shared, not copied (the encoder draws on a clone).
  void offer(const cv::Mat& image, const std::vector<Detection>* detections);

 private:
  void run();
  void encode(cv::Mat image, const std::vector<Detection>& detections);

  Hub& hub_;
  Config config_;
  std::mutex mutex_;  // everything below
  std::condition_variable wake_;
  RateGate rate_;
  std::optional<std::pair<cv::Mat, std::vector<Detection>>> slot_;
  bool running_ = false;
  std::thread thread_;
};

// Boxes and "class 0.87" labels drawn on `image`.
void draw_detections(cv::Mat& image, const std::vector<Detection>& detections);
// One part of the multipart/x-mixed-replace stream (boundary "semvtrframe").
std::string mjpeg_part(const std::vector<std::uint8_t>& jpeg);

}  // namespace semvtr::server::detail
