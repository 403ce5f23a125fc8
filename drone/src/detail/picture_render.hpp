#pragma once
// Drawing appearance pictures and light into the simulator's camera picture (render.cpp).

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "detail/geometry.hpp"
#include "semvtr/drone/world.hpp"

namespace semvtr::detail {

// Depth in front of the camera below which pictures are clipped (metres).
constexpr double kPictureNear_m = 0.05;

// The multiplier of all spots at a floor point: gain at a spot's centre falling with a raised
// cosine to 1 at its radius; spots multiply.
double spot_gain(const std::vector<Spot>& spots, const Point2& at);

// Draws object.appearance's picture (which must be loaded) alpha-blended over `image`, scaled to
// fit the object's width x height keeping its aspect ratio, bottom on its base, its colours
// multiplied by `gain`. Only the picture's bounding rectangle is warped.
void draw_picture(cv::Mat& image, const PinholeCamera& camera, const WorldObject& object, double gain);

// Multiplies the floor's pixels by the spots' gain where the pixel's ray meets the arena's floor
// (computed on an 8 px grid and interpolated: the gain is smooth). Call before drawing walls and
// objects: every pixel whose ray meets the floor is then floor.
void light_floor(cv::Mat& image, const PinholeCamera& camera, const Arena& arena, const std::vector<Spot>& spots);

// Gaussian sensor noise (sigma in 0..255 units) for frames of `frame` size: drawn once from
// `seed` (its own generator), kNoiseMargin_px larger than the frame each way; each frame adds a
// window of it at an offset chosen by the frame's key, so frames differ without a million draws
// each. Kept as its positive part `up` and negative part `down` (8 bit) for two saturating SIMD
// passes.
constexpr int kNoiseMargin_px = 64;
struct NoiseBank {
  NoiseBank(cv::Size frame, double sigma, std::uint64_t seed);
  cv::Mat up, down;
};

// Exposure and tint, then the noise window for `frame_key` (noise null: none).
void apply_light(cv::Mat& image, const Lighting& light, const NoiseBank* noise, std::uint64_t frame_key);

}  // namespace semvtr::detail
