// The corrections before the network (detail/preprocess.hpp) on hand-made frames whose outcome
// is known in closed form: a tinted flat frame comes out gray, a dim one at the asked level,
// noise shrinks as the filter says.

#include <cmath>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "detail/preprocess.hpp"

using namespace semvtr;

namespace {

// A flat frame of B, G, R levels.
cv::Mat flat(double b, double g, double r) { return cv::Mat(120, 160, CV_8UC3, cv::Scalar(b, g, r)); }

// A horizontal ramp 0..255 with each channel multiplied by its tint (a warm light: R up, B down).
cv::Mat tinted_ramp(double b, double g, double r) {
  cv::Mat m(64, 256, CV_8UC3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      m.at<cv::Vec3b>(y, x) = {cv::saturate_cast<uchar>(x * b), cv::saturate_cast<uchar>(x * g),
                               cv::saturate_cast<uchar>(x * r)};
  return m;
}

cv::Mat with_noise(const cv::Mat& m, double sigma) {
  cv::Mat noise(m.size(), CV_16SC3);
  cv::theRNG().state = 12345;
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(sigma));
  cv::Mat out;
  m.convertTo(out, CV_16SC3);
  out += noise;
  out.convertTo(out, CV_8UC3);
  return out;
}

double channel_stddev(const cv::Mat& m, int c) {
  cv::Scalar mean, sd;
  cv::meanStdDev(m, mean, sd);
  return sd[c];
}

DetectorConfig balanced(WhiteBalance w) {
  DetectorConfig c;
  c.white_balance = w;
  return c;
}

}  // namespace

TEST_CASE("with every correction off the frame is passed on as it is, not copied") {
  const cv::Mat frame = flat(10, 20, 30);
  const cv::Mat out = detail::preprocess(frame, DetectorConfig{});
  CHECK(out.data == frame.data);
  CHECK_FALSE(detail::preprocesses(DetectorConfig{}));
}

TEST_CASE("gray world turns a warm flat frame gray at its own level") {
  // 100 gray under the dim room's tint [1.1, 0.95, 0.75] (R, G, B): B 75, G 95, R 110, mean 93.3.
  const cv::Mat out = detail::preprocess(flat(75, 95, 110), balanced(WhiteBalance::gray_world));
  const cv::Scalar m = cv::mean(out);
  CHECK(m[0] == Approx(93.33).margin(0.5));
  CHECK(m[1] == Approx(93.33).margin(0.5));
  CHECK(m[2] == Approx(93.33).margin(0.5));
}

TEST_CASE("gray world's gains are the channel means' mean over each channel's mean") {
  const auto g = detail::gray_world_gains(flat(50, 100, 150));
  CHECK(g[0] == Approx(2.0));
  CHECK(g[1] == Approx(1.0));
  CHECK(g[2] == Approx(100.0 / 150));
}

TEST_CASE("the percentile balance makes the channels' bright ends equal") {
  // The ramp's 99th percentile is level 253 (x = 253 of 0..255) times each tint.
  const cv::Mat ramp = tinted_ramp(0.75, 0.95, 1.0);
  const auto g = detail::percentile_gains(ramp, 99);
  const double b = std::floor(253 * 0.75), gr = std::floor(253 * 0.95), r = 253, m = (b + gr + r) / 3;
  CHECK(g[0] == Approx(m / b).epsilon(0.01));
  CHECK(g[1] == Approx(m / gr).epsilon(0.01));
  CHECK(g[2] == Approx(m / r).epsilon(0.01));
  const cv::Mat out = detail::preprocess(ramp, balanced(WhiteBalance::percentile));
  // Across the ramp the channels now agree within the rounding of two 8-bit steps.
  cv::Mat diff;
  cv::Mat ch[3];
  cv::split(out, ch);
  cv::absdiff(ch[0], ch[2], diff);
  double worst = 0;
  cv::minMaxLoc(diff(cv::Rect(0, 0, 240, ramp.rows)), nullptr, &worst);  // below saturation
  CHECK(worst <= 3);
}

TEST_CASE("the level brings a dim frame's mean to the target, keeping the balance") {
  DetectorConfig c = balanced(WhiteBalance::gray_world);
  c.target_mean = 110;
  const cv::Scalar m = cv::mean(detail::preprocess(flat(30, 38, 44), c));
  for (int ch = 0; ch < 3; ++ch) CHECK(m[ch] == Approx(110).margin(0.5));
  c.white_balance = WhiteBalance::off;  // the level alone keeps the channels' ratios
  const cv::Scalar k = cv::mean(detail::preprocess(flat(30, 40, 50), c));
  CHECK(k[0] == Approx(82.5).margin(0.5));
  CHECK(k[1] == Approx(110).margin(0.5));
  CHECK(k[2] == Approx(137.5).margin(0.5));
}

TEST_CASE("no gain exceeds the limit: a nearly black channel is not blown up") {
  // Mean 40.67: blue would need a gain of 20.3; it gets kMaxGain.
  const cv::Scalar m = cv::mean(detail::preprocess(flat(2, 60, 60), balanced(WhiteBalance::gray_world)));
  CHECK(m[0] == Approx(2 * detail::kMaxGain).margin(0.5));
  CHECK(m[1] == Approx(40.67).margin(0.5));
  CHECK(m[2] == Approx(40.67).margin(0.5));
}

TEST_CASE("the Gaussian denoise shrinks white noise by the kernel's norm") {
  // Independent noise through a separable kernel k x k: its sigma times sum(k_i^2) (7 taps at
  // sigma 1: 0.282), plus the output's own 8-bit rounding.
  DetectorConfig c;
  c.denoise = Denoise::gaussian;
  c.denoise_px = 1;
  const cv::Mat noisy = with_noise(flat(128, 128, 128), 10);
  const cv::Mat k = cv::getGaussianKernel(7, 1, CV_64F);
  const double expected = std::hypot(10 * k.dot(k), std::sqrt(1.0 / 12));
  const cv::Mat out = detail::preprocess(noisy, c);
  for (int ch = 0; ch < 3; ++ch) {
    CHECK(channel_stddev(noisy, ch) == Approx(10).epsilon(0.03));
    CHECK(channel_stddev(out, ch) == Approx(expected).epsilon(0.08));
  }
  CHECK(cv::mean(out)[1] == Approx(128).margin(0.3));  // no change of level
}

TEST_CASE("the median denoise shrinks white noise as a median of 9 samples does") {
  // The median of 9 normal samples has a sigma of about 0.41 of theirs (pi / 18 asymptotically:
  // 0.418; 0.41 exactly at 9).
  DetectorConfig c;
  c.denoise = Denoise::median;
  c.denoise_px = 1;  // 3 x 3
  const cv::Mat out = detail::preprocess(with_noise(flat(128, 128, 128), 10), c);
  for (int ch = 0; ch < 3; ++ch) CHECK(channel_stddev(out, ch) == Approx(4.1).margin(0.4));
}

TEST_CASE("the noise estimate reads the sigma of white noise and about 0 on a clean ramp") {
  CHECK(detail::noise_sigma(with_noise(flat(128, 128, 128), 6)) == Approx(6).epsilon(0.1));
  CHECK(detail::noise_sigma(with_noise(flat(128, 128, 128), 13)) == Approx(13).epsilon(0.1));
  CHECK(detail::noise_sigma(tinted_ramp(1, 1, 1)) < 0.5);  // a plane: the mask cancels it
}

TEST_CASE("with a noise floor only frames as noisy as that are denoised") {
  DetectorConfig c;
  c.denoise = Denoise::gaussian;
  c.denoise_min_noise = 5;
  const cv::Mat clean = tinted_ramp(0.8, 0.9, 1.0);
  CHECK(cv::norm(detail::preprocess(clean, c), clean, cv::NORM_INF) == 0);  // left as it was
  const cv::Mat noisy = with_noise(flat(60, 60, 60), 3);
  CHECK(channel_stddev(detail::preprocess(noisy, c), 1) == Approx(channel_stddev(noisy, 1)));
  c.target_mean = 120;  // the noise after the level's gain of 2 is 6: over the floor
  const cv::Mat out = detail::preprocess(noisy, c);
  CHECK(cv::mean(out)[1] == Approx(120).margin(0.5));
  CHECK(channel_stddev(out, 1) < 0.5 * 2 * channel_stddev(noisy, 1));
}
