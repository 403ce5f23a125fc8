#include "detail/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace semvtr::detail {
namespace {

double mean_of(const ChannelGains& v) { return (v[0] + v[1] + v[2]) / 3; }

// The channels' levels `levels` made equal at their mean: gain = mean / level.
ChannelGains equalizing(const ChannelGains& levels) {
  const double m = mean_of(levels);
  ChannelGains g{};
  for (int c = 0; c < 3; ++c) g[c] = levels[c] > 0 ? m / levels[c] : kMaxGain;
  return g;
}

cv::Mat denoised(const cv::Mat& bgr, const DetectorConfig& c) {
  cv::Mat out;
  if (c.denoise == Denoise::gaussian)
    cv::GaussianBlur(bgr, out, cv::Size(), c.denoise_px);
  else if (c.denoise == Denoise::median)
    cv::medianBlur(bgr, out, 2 * static_cast<int>(std::lround(c.denoise_px)) + 1);
  else
    cv::bilateralFilter(bgr, out, -1, c.denoise_level, c.denoise_px);
  return out;
}

}  // namespace

double noise_sigma(const cv::Mat& bgr) {
  if (bgr.rows < 3 || bgr.cols < 3) return 0;
  cv::Mat response;
  const cv::Mat mask = (cv::Mat_<float>(3, 3) << 1, -2, 1, -2, 4, -2, 1, -2, 1);
  cv::filter2D(bgr, response, CV_32F, mask);               // each channel
  const cv::Rect inner(1, 1, bgr.cols - 2, bgr.rows - 2);  // the border's response is not noise
  const cv::Scalar m = cv::mean(cv::abs(response(inner)));
  const double mean_abs = (m[0] + m[1] + m[2]) / 3;
  // E|N * mask| = sqrt(2 / pi) * sigma * |mask|_2, |mask|_2 = 6.
  return mean_abs * std::sqrt(std::numbers::pi / 2) / 6;
}

ChannelGains gray_world_gains(const cv::Mat& bgr) {
  const cv::Scalar m = cv::mean(bgr);
  return equalizing({m[0], m[1], m[2]});
}

ChannelGains percentile_gains(const cv::Mat& bgr, float percentile) {
  std::array<std::array<std::uint32_t, 256>, 3> histogram{};
  for (int y = 0; y < bgr.rows; ++y) {
    const std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, p += 3)
      for (int c = 0; c < 3; ++c) ++histogram[c][p[c]];
  }
  const double below = bgr.total() * percentile / 100.0;  // pixels at or under the level
  ChannelGains levels{};
  for (int c = 0; c < 3; ++c) {
    double count = 0;
    int level = 0;
    while (level < 255 && (count += histogram[c][level]) < below) ++level;
    levels[c] = level;
  }
  return equalizing(levels);
}

ChannelGains with_mean(const cv::Mat& bgr, ChannelGains gains, float target_mean) {
  const cv::Scalar m = cv::mean(bgr);
  const double level = (gains[0] * m[0] + gains[1] * m[1] + gains[2] * m[2]) / 3;
  const double k = level > 0 ? target_mean / level : kMaxGain;
  for (double& g : gains) g *= k;
  return gains;
}

bool preprocesses(const DetectorConfig& c) {
  return c.denoise != Denoise::off || c.white_balance != WhiteBalance::off || c.target_mean > 0;
}

std::string describe_preprocess(const DetectorConfig& c) {
  const auto json = to_json(c);
  std::ostringstream s;
  const auto separate = [&] {
    if (s.tellp() > 0) s << ", ";
  };
  if (c.white_balance != WhiteBalance::off) s << json.at("white_balance").get<std::string>();
  if (c.target_mean > 0) {
    separate();
    s << "mean " << c.target_mean;
  }
  if (c.denoise != Denoise::off) {
    separate();
    s << json.at("denoise").get<std::string>() << " " << c.denoise_px << " px";
    if (c.denoise == Denoise::bilateral) s << " / " << c.denoise_level;
    if (c.denoise_min_noise > 0) s << " from noise " << c.denoise_min_noise;
  }
  return s.str();
}

ChannelGains balance_gains(const cv::Mat& bgr, const DetectorConfig& c) {
  ChannelGains gains{1, 1, 1};
  if (c.white_balance == WhiteBalance::gray_world)
    gains = gray_world_gains(bgr);
  else if (c.white_balance == WhiteBalance::percentile)
    gains = percentile_gains(bgr, c.white_percentile);
  if (c.target_mean > 0) gains = with_mean(bgr, gains, c.target_mean);
  for (double& g : gains) g = std::min(g, kMaxGain);
  return gains;
}

cv::Mat preprocess(const cv::Mat& bgr, const DetectorConfig& c) {
  if (!preprocesses(c)) return bgr;
  const ChannelGains gains = balance_gains(bgr, c);  // the mean is the same before denoising
  cv::Mat out = bgr;
  // The noise as the network will see it: after the gains (a camera's noise reduction follows its gain).
  if (c.denoise != Denoise::off &&
      (c.denoise_min_noise <= 0 || noise_sigma(bgr) * mean_of(gains) >= c.denoise_min_noise))
    out = denoised(bgr, c);
  if (gains == ChannelGains{1, 1, 1}) return out;
  cv::Mat lut(1, 256, CV_8UC3);
  for (int v = 0; v < 256; ++v)
    for (int ch = 0; ch < 3; ++ch) lut.at<cv::Vec3b>(0, v)[ch] = cv::saturate_cast<std::uint8_t>(v * gains[ch]);
  cv::Mat balanced;
  cv::LUT(out, lut, balanced);
  return balanced;
}

}  // namespace semvtr::detail
