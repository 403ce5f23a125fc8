#include "detail/picture.hpp"

#include <filesystem>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace semvtr {
namespace {

constexpr int kSmallestLevel_px = 4;

cv::Mat premultiplied(const cv::Mat& bgra) {
  cv::Mat out(bgra.size(), CV_8UC4);
  bgra.forEach<cv::Vec4b>([&](const cv::Vec4b& p, const int* at) {
    const int a = p[3];
    out.at<cv::Vec4b>(at[0], at[1]) = {static_cast<uchar>((p[0] * a + 127) / 255),
                                       static_cast<uchar>((p[1] * a + 127) / 255),
                                       static_cast<uchar>((p[2] * a + 127) / 255), p[3]};
  });
  return out;
}

cv::Mat to_bgra8(cv::Mat m) {
  if (m.depth() == CV_16U)
    m.convertTo(m, CV_8U, 1.0 / 257);
  else if (m.depth() != CV_8U)
    m.convertTo(m, CV_8U);
  cv::Mat out;
  if (m.channels() == 1)
    cv::cvtColor(m, out, cv::COLOR_GRAY2BGRA);
  else if (m.channels() == 3)
    cv::cvtColor(m, out, cv::COLOR_BGR2BGRA);
  else
    out = m;
  return out;
}

}  // namespace

Picture::Picture(const cv::Mat& bgra) {
  levels_.push_back(premultiplied(bgra));
  while (levels_.back().cols >= 2 * kSmallestLevel_px && levels_.back().rows >= 2 * kSmallestLevel_px) {
    cv::Mat half;
    cv::resize(levels_.back(), half, cv::Size(levels_.back().cols / 2, levels_.back().rows / 2), 0, 0, cv::INTER_AREA);
    levels_.push_back(half);
  }
}

const cv::Mat& Picture::level_for(double width_px, double height_px) const {
  std::size_t i = 0;
  while (i + 1 < levels_.size() && levels_[i + 1].cols >= width_px && levels_[i + 1].rows >= height_px) ++i;
  return levels_[i];
}

std::shared_ptr<const Picture> read_picture(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw std::runtime_error(path + " is not there");
  if (std::filesystem::file_size(path, ec) == 0) throw std::runtime_error(path + " is empty (0 bytes)");
  const cv::Mat raw = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (raw.empty() || raw.channels() == 2) throw std::runtime_error(path + " is not a picture OpenCV can read");
  const cv::Mat bgra = to_bgra8(raw);
  double max_alpha = 0;
  cv::Mat alpha;
  cv::extractChannel(bgra, alpha, 3);
  cv::minMaxLoc(alpha, nullptr, &max_alpha);
  if (max_alpha == 0) throw std::runtime_error(path + " is fully transparent");
  return std::make_shared<const Picture>(bgra);
}

}  // namespace semvtr
