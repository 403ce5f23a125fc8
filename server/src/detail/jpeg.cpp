#include "detail/jpeg.hpp"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace semvtr::server::detail {

std::vector<std::uint8_t> encode_jpeg(const cv::Mat& image, int quality) {
  std::vector<std::uint8_t> jpeg;
  if (!image.empty()) cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality});
  return jpeg;
}

std::vector<std::uint8_t> thumbnail_jpeg(const cv::Mat& image, int width, int quality) {
  if (image.empty() || width <= 0) return {};
  cv::Mat small;
  const double scale = std::min(1.0, double(width) / image.cols);
  cv::resize(image, small, {}, scale, scale, cv::INTER_AREA);
  return encode_jpeg(small, quality);
}

}  // namespace semvtr::server::detail
