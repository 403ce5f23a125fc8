#pragma once
// The frame's corrections before the network (DetectorConfig: denoise, white_balance,
// target_mean): what a camera's image pipeline does for frames taken in other light. Plain
// image arithmetic on 8-bit BGR frames, no OpenCV DNN.

#include <array>
#include <string>

#include <opencv2/core/mat.hpp>

#include "semvtr/detector/detector.hpp"

namespace semvtr::detail {

using ChannelGains = std::array<double, 3>;  // B, G, R multipliers

// Gray world: each channel's mean brought to the mean of the three (the level kept).
ChannelGains gray_world_gains(const cv::Mat& bgr);
// Each channel's `percentile` (0..100) level brought to the mean of the three channels' (the
// bright end taken as neutral, as a camera's white patch balance does; the level kept).
ChannelGains percentile_gains(const cv::Mat& bgr, float percentile);
// `gains` scaled together so that the frame's mean over its channels becomes `target_mean`
// (0..255) once they are applied.
ChannelGains with_mean(const cv::Mat& bgr, ChannelGains gains, float target_mean);

// The sensor noise of a frame, sigma in 0..255 levels per channel, by Immerkaer's estimator
// (1996): the mean absolute response to a Laplacian difference mask, which cancels planes and
// most edges, scaled to a Gaussian's sigma (edges and texture read as a little noise).
double noise_sigma(const cv::Mat& bgr);

inline constexpr double kMaxGain = 4.0;  // a black or one-coloured frame is not blown up
// The white balance's and the level's gains together, each at most kMaxGain.
ChannelGains balance_gains(const cv::Mat& bgr, const DetectorConfig& config);

// The corrections the config asks for, in order: denoise (when the noise after the gains is at
// least denoise_min_noise), white balance and level. Returns `bgr` itself (shared, not copied)
// when they are all off.
cv::Mat preprocess(const cv::Mat& bgr, const DetectorConfig& config);
bool preprocesses(const DetectorConfig& config);  // any correction on
// The corrections on, e.g. "gray_world, mean 110, bilateral 2 px / 40 from noise 5".
std::string describe_preprocess(const DetectorConfig& config);

}  // namespace semvtr::detail
