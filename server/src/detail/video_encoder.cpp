#include "detail/video_encoder.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>

#include <opencv2/imgproc.hpp>

#include "detail/jpeg.hpp"

namespace semvtr::server::detail {

VideoEncoder::VideoEncoder(Hub& hub, Config config) : hub_(hub), config_(config) { rate_.hz = config_.fps; }

VideoEncoder::~VideoEncoder() { stop(); }

void VideoEncoder::start() {
  std::lock_guard lock(mutex_);
  if (running_) return;
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void VideoEncoder::stop() {
  {
    std::lock_guard lock(mutex_);
    running_ = false;
    slot_.reset();
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void VideoEncoder::offer(const cv::Mat& image, const std::vector<Detection>* detections) {
  if (image.empty() || !hub_.has_subscribers(Channel::video)) return;
  {
    std::lock_guard lock(mutex_);
    if (!running_ || !rate_.due(RateGate::Clock::now())) return;
    slot_.emplace(image, detections ? *detections : std::vector<Detection>{});
  }
  wake_.notify_one();
}

// The thread boundary: a frame that fails is lost and reported, never the thread.
void VideoEncoder::run() {
  while (true) {
    std::pair<cv::Mat, std::vector<Detection>> job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return slot_ || !running_; });
      if (!running_) return;
      job = std::move(*slot_);
      slot_.reset();
    }
    try {
      encode(std::move(job.first), job.second);
    } catch (const std::exception& e) {
      std::cerr << "semvtr serve: error: video frame not encoded: " << e.what() << "\n";
    }
  }
}

void VideoEncoder::encode(cv::Mat image, const std::vector<Detection>& detections) {
  cv::Mat drawn = image.clone();
  draw_detections(drawn, detections);
  hub_.publish(Channel::video, mjpeg_part(encode_jpeg(drawn, config_.jpeg_quality)));
}

void draw_detections(cv::Mat& image, const std::vector<Detection>& detections) {
  for (const auto& d : detections) {
    const cv::Point p1(int(d.box.x1), int(d.box.y1)), p2(int(d.box.x2), int(d.box.y2));
    const cv::Scalar colour(40, 220, 60);
    cv::rectangle(image, p1, p2, colour, 2);
    char label[96];
    std::snprintf(label, sizeof label, "%s %.2f", d.class_name.c_str(), d.confidence);
    int baseline = 0;
    const auto size = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline);
    const cv::Point at(p1.x, std::max(p1.y, size.height + 4));
    cv::rectangle(image, at + cv::Point(0, -size.height - 4), at + cv::Point(size.width + 4, 0), colour, cv::FILLED);
    cv::putText(image, label, at + cv::Point(2, -3), cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  }
}

std::string mjpeg_part(const std::vector<std::uint8_t>& jpeg) {
  std::string part =
      "--semvtrframe\r\nContent-Type: image/jpeg\r\nContent-Length: " + std::to_string(jpeg.size()) + "\r\n\r\n";
  part.append(jpeg.begin(), jpeg.end());
  part += "\r\n";
  return part;
}

}  // namespace semvtr::server::detail
