#include "frame_source.hpp"

#include <algorithm>
#include <iostream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

namespace semvtr::app {
namespace {

bool is_image(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp" || ext == ".ppm";
}

}  // namespace

FrameSource::FrameSource(const std::string& video, const std::string& folder, double fps) : fps_(fps) {
  if (video.empty() == folder.empty()) throw std::invalid_argument("give exactly one of --video FILE and --frames DIR");
  if (fps <= 0) throw std::invalid_argument("--fps must be positive");
  if (!video.empty()) {
    if (!std::filesystem::is_regular_file(video)) throw std::invalid_argument("no video file '" + video + "'");
    if (!video_.open(video)) throw std::invalid_argument("cannot open video '" + video + "'");
    const double own = video_.get(cv::CAP_PROP_FPS);
    if (own > 0) fps_ = own;
    return;
  }
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec))
    if (e.is_regular_file() && is_image(e.path())) files_.push_back(e.path());
  if (ec) throw std::invalid_argument("cannot read folder '" + folder + "': " + ec.message());
  if (files_.empty()) throw std::invalid_argument("no .jpg/.png/.bmp/.ppm image in '" + folder + "'");
  std::sort(files_.begin(), files_.end());
}

std::optional<Frame> FrameSource::next() {
  Frame f;
  if (video_.isOpened()) {
    if (!video_.read(f.bgr) || f.bgr.empty()) return std::nullopt;
  } else {
    while (f.bgr.empty()) {
      if (next_file_ >= files_.size()) return std::nullopt;
      const auto& path = files_[next_file_++];
      f.bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
      if (f.bgr.empty()) std::cerr << "semvtr: skipping unreadable image '" << path.string() << "'\n";
    }
  }
  f.index = index_++;
  f.t_s = f.index / fps_;
  return f;
}

}  // namespace semvtr::app
