#pragma once
// Worlds with pictures for the picture tests: synthetic pictures written to a temporary folder
// (known sizes and colours, so that what the render draws can be computed by hand) and an empty
// room around them.

#include <filesystem>
#include <string>

#include <unistd.h>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "semvtr/drone/world.hpp"

namespace semvtr::test {

inline const std::filesystem::path kPictureDir = std::filesystem::temp_directory_path() / "semvtr-picture-tests";
inline const std::string kStamps = "/usr/share/tuxpaint/stamps/";

// Fails (never skips) when Debian's picture package is not installed.
inline void require_stamps() {
  if (!std::filesystem::is_directory(kStamps))
    FAIL("the tuxpaint stamps are missing: install the Debian package tuxpaint-stamps-default");
}

// Writes a BGRA PNG into kPictureDir and returns its file name there. Written aside and renamed
// into place, so that test cases run in parallel (ctest -j) never read a half-written file.
inline std::string write_picture(const std::string& name, const cv::Mat& bgra) {
  std::filesystem::create_directories(kPictureDir);
  const auto aside = kPictureDir / (name + "." + std::to_string(::getpid()) + ".png");
  REQUIRE(cv::imwrite(aside.string(), bgra));
  std::filesystem::rename(aside, kPictureDir / name);
  return name;
}

// A w x h picture of one opaque colour (BGR).
inline std::string solid_picture(const std::string& name, int w, int h, cv::Scalar bgr) {
  return write_picture(name, cv::Mat(h, w, CV_8UC4, cv::Scalar(bgr[0], bgr[1], bgr[2], 255)));
}

// The default world's room, camera level (pitch 0), no walls, no objects, no false positives.
inline nlohmann::json empty_room() {
  nlohmann::json j = to_json(default_world());
  j["walls"] = nlohmann::json::array();
  j["objects"] = nlohmann::json::array();
  j["camera"]["pitch_deg"] = 0.0;
  j["detector"]["false_positives_per_frame"] = 0.0;
  return j;
}

// An object showing `image` (a file name in kPictureDir), base centre `at`, size w x d x h.
inline nlohmann::json picture_object(const std::string& id, const std::string& image, const std::string& facing,
                                     Point3 at, Point3 size, double yaw_deg = 0) {
  return {{"id", id},
          {"class", "stop sign"},
          {"position", {at.x, at.y, at.z}},
          {"size", {size.x, size.y, size.z}},
          {"yaw_deg", yaw_deg},
          {"detectability", 1.0},
          {"appearance", {{"image", image}, {"facing", facing}}}};
}

// Parses `j` as a world file lying in kPictureDir (so that its relative image names resolve).
inline World picture_world(const nlohmann::json& j) { return parse_world(j, (kPictureDir / "world.json").string()); }

}  // namespace semvtr::test
