// semvtr detect: runs the detector on image files and prints what it sees.

#include <iomanip>
#include <iostream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "semvtr/detector/detector.hpp"

namespace semvtr::app {
namespace {

struct DetectArgs {
  std::vector<std::string> images;
  DetectorConfig config;
  bool json = false;
};

DetectArgs parse_detect_args(const Args& args) {
  DetectArgs out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (parse_detector_option(args, i, out.config)) continue;
    if (args[i] == "--json")
      out.json = true;
    else if (args[i].starts_with("--"))
      throw std::invalid_argument("unknown option '" + args[i] + "'");
    else
      out.images.push_back(args[i]);
  }
  if (out.images.empty()) throw std::invalid_argument("no image given (see --help)");
  out.config = checked_detector_config(out.config);
  return out;
}

nlohmann::json detection_json(const Detection& d) {
  return {{"class_id", d.class_id},
          {"class", d.class_name},
          {"confidence", d.confidence},
          {"box", {d.box.x1, d.box.y1, d.box.x2, d.box.y2}}};
}

void print_text(const std::string& image, const std::vector<Detection>& dets) {
  std::cout << image << ": " << dets.size() << " objects\n" << std::fixed;
  for (const auto& d : dets)
    std::cout << "  " << d.class_name << " " << std::setprecision(2) << d.confidence << " box " << std::setprecision(0)
              << d.box.x1 << " " << d.box.y1 << " " << d.box.x2 << " " << d.box.y2 << "\n";
}

}  // namespace

int run_detect(const Args& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << "usage: semvtr detect IMAGE... [--json] [detector options]\n"
                 "Prints the objects the detector finds in each image: one line per object\n"
                 "(class, confidence, box x1 y1 x2 y2 in pixels), or with --json one JSON\n"
                 "object per image.\n\ndetector options:\n"
              << kDetectorOptionsHelp;
    return 0;
  }
  const DetectArgs parsed = parse_detect_args(args);
  const auto detector = make_detector(parsed.config);
  int status = 0;
  for (const auto& image : parsed.images) {
    const cv::Mat bgr = cv::imread(image, cv::IMREAD_COLOR);
    if (bgr.empty()) {
      std::cerr << "semvtr detect: cannot read image '" << image << "'\n";
      status = 1;
      continue;
    }
    const auto dets = detector->detect(bgr);
    if (!parsed.json) {
      print_text(image, dets);
      continue;
    }
    nlohmann::json j = {
        {"image", image}, {"width", bgr.cols}, {"height", bgr.rows}, {"detections", nlohmann::json::array()}};
    for (const auto& d : dets) j["detections"].push_back(detection_json(d));
    std::cout << j.dump() << "\n";
  }
  return status;
}

}  // namespace semvtr::app
