// semvtr detect: runs the detector on image files and prints what it sees.

#include <iomanip>
#include <iostream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "semvtr/detector/detector.hpp"

namespace semvtr::app {
namespace {

constexpr const char* kDetectHelp =
    "usage: semvtr detect IMAGE... [--model FILE] [--labels FILE] [--darknet-cfg FILE]\n"
    "                     [--size WxH] [--threshold T] [--json]\n"
    "Prints the objects the detector finds in each image: one line per object, or with --json\n"
    "one JSON object per image. The default model is models/ssd_mobilenet_v2_coco.onnx\n"
    "(fetch it with `bash scripts/setup-models.sh`); --darknet-cfg selects a Darknet YOLO\n"
    "whose .weights --model names.\n";

struct DetectArgs {
  std::vector<std::string> images;
  DetectorConfig config;
  bool json = false;
};

void parse_size(const std::string& s, DetectorConfig& c) {
  const auto x = s.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument(s);
    c.input_width = std::stoi(s.substr(0, x));
    c.input_height = std::stoi(s.substr(x + 1));
  } catch (const std::logic_error&) {
    throw std::invalid_argument("--size expects WxH, e.g. 416x416, got '" + s + "'");
  }
}

DetectArgs parse_detect_args(const Args& args) {
  DetectArgs out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
      return args[++i];
    };
    if (a == "--json") out.json = true;
    else if (a == "--model") out.config.model_path = value();
    else if (a == "--labels") out.config.labels_path = value();
    else if (a == "--darknet-cfg") {
      out.config.kind = DetectorKind::yolo_darknet;
      out.config.config_path = value();
    } else if (a == "--size") parse_size(value(), out.config);
    else if (a == "--threshold") out.config.confidence_threshold = std::stof(value());
    else if (a.starts_with("--")) throw std::invalid_argument("unknown option '" + a + "'");
    else out.images.push_back(a);
  }
  if (out.images.empty()) throw std::invalid_argument("no image given (see --help)");
  // Validates the ranges the same way a configuration file would.
  out.config = detector_config_from_json(to_json(out.config));
  return out;
}

nlohmann::json detection_json(const Detection& d) {
  return {{"class_id", d.class_id}, {"class", d.class_name}, {"confidence", d.confidence},
          {"box", {d.box.x1, d.box.y1, d.box.x2, d.box.y2}}};
}

void print_text(const std::string& image, const std::vector<Detection>& dets) {
  std::cout << image << ": " << dets.size() << " objects\n" << std::fixed;
  for (const auto& d : dets)
    std::cout << "  " << d.class_name << " " << std::setprecision(2) << d.confidence
              << " box " << std::setprecision(0) << d.box.x1 << " " << d.box.y1 << " "
              << d.box.x2 << " " << d.box.y2 << "\n";
}

}  // namespace

int run_detect(const Args& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << kDetectHelp;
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
    nlohmann::json j = {{"image", image}, {"width", bgr.cols}, {"height", bgr.rows},
                        {"detections", nlohmann::json::array()}};
    for (const auto& d : dets) j["detections"].push_back(detection_json(d));
    std::cout << j.dump() << "\n";
  }
  return status;
}

}  // namespace semvtr::app
