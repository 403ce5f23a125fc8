#pragma once
// An appearance image ready to draw (world.hpp's Appearance::picture).

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace semvtr {

// Premultiplied BGRA (CV_8UC4) levels, each half the size of the one before (cv::INTER_AREA), so
// that a picture drawn small is warped from a level near its drawn size and does not alias.
class Picture {
 public:
  // `bgra`: 8-bit BGRA, straight alpha, at least 1x1.
  explicit Picture(const cv::Mat& bgra);

  int width() const { return levels_.front().cols; }
  int height() const { return levels_.front().rows; }
  // The smallest level still at least `width_px` x `height_px` (the full picture when the drawn
  // size exceeds it).
  const cv::Mat& level_for(double width_px, double height_px) const;

 private:
  std::vector<cv::Mat> levels_;
};

// Reads an image file (any format OpenCV reads; gray, BGR, BGRA, 16 bit). Throws
// std::runtime_error saying what is wrong: not there, empty (0 bytes), not a picture, fully
// transparent.
std::shared_ptr<const Picture> read_picture(const std::string& path);

}  // namespace semvtr
