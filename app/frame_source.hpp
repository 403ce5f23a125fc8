#pragma once
// Frames from a recorded video or from an image folder (files sorted by name), with times.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/videoio.hpp>

namespace semvtr::app {

struct Frame {
  cv::Mat bgr;
  int index = 0;   // 0-based position in the source
  double t_s = 0;  // index / fps
};

class FrameSource {
 public:
  // Exactly one of `video` and `folder` is non-empty. `fps` times folder frames; a video's own
  // frame rate is used when it has one. Throws std::invalid_argument when nothing can be read.
  FrameSource(const std::string& video, const std::string& folder, double fps);

  // The next frame, or empty at the end. Unreadable images in a folder are skipped with a
  // message on stderr.
  std::optional<Frame> next();

 private:
  cv::VideoCapture video_;
  std::vector<std::filesystem::path> files_;
  std::size_t next_file_ = 0;
  double fps_ = 30;
  int index_ = 0;
};

}  // namespace semvtr::app
