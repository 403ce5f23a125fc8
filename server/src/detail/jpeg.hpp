#pragma once
// JPEG encoding for the video stream and the keyframe thumbnails.

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace semvtr::server::detail {

// Empty for an empty image. quality 1..100.
std::vector<std::uint8_t> encode_jpeg(const cv::Mat& image, int quality);
// Scaled down to at most `width` pixels wide, keeping the aspect ratio; empty when width <= 0.
std::vector<std::uint8_t> thumbnail_jpeg(const cv::Mat& image, int width, int quality);

}  // namespace semvtr::server::detail
