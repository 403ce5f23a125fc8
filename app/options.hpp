#pragma once
// Command-line option helpers shared by the subcommands, and the options choosing the detector.

#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "semvtr/detector/detector.hpp"

namespace semvtr::app {

// Help lines for the options below.
inline constexpr const char* kDetectorOptionsHelp =
    "  --model ssd|ssd-float|nanodet\n"
    "                      the models `bash scripts/setup-models.sh` derives: SSD MobileNet V2\n"
    "                      (the default: its lean graph, same detections, faster), the same\n"
    "                      SSD as the plain float graph, or NanoDet (416x416, threshold 0.3);\n"
    "                      give it before the options below, which override its defaults\n"
    "  --model FILE        the model file: an SSD .onnx (default\n"
    "                      models/ssd_mobilenet_v2_coco_lean.onnx) or Darknet .weights\n"
    "  --darknet-cfg FILE  a Darknet YOLO .cfg: --model then names its .weights\n"
    "  --labels FILE       class names, one a line (default models/coco_labels.txt)\n"
    "  --size WxH          network input size (default 300x300)\n"
    "  --threshold T       detector confidence threshold, 0..1 (default 0.4)\n"
    "  --landmark-confidence C  the mission keeps detections of at least C as landmarks\n"
    "                      (its filter.min_confidence; a --config that sets that wins), 0..1;\n"
    "                      0: the threshold (default: SSD 0.55, NanoDet 0, its threshold)\n"
    "  --tile PX           also read a PX x PX square of the frame's middle at the input size,\n"
    "                      for far objects (default 0: off; costs a second pass per frame)\n"
    "  --tiles N           N such tiles in a row, each overlapping the next by half (default 1)\n"
    "  --tile-center-y F   the tile's centre, 0 top .. 1 bottom of the frame (default 0.7)\n"
    "  corrections before the network (all off by default; for frames taken in other light):\n"
    "  --white-balance off|gray_world|percentile\n"
    "                      make the channels' means (or --white-percentile P levels, default 99)\n"
    "                      equal, as a camera's auto white balance does\n"
    "  --target-mean M     scale the frame to a mean level of M, 1..255 (default 0: keep)\n"
    "  --denoise off|gaussian|median|bilateral\n"
    "                      filter the frame first: --denoise-px PX (default 1; the Gaussian's\n"
    "                      sigma, the median's radius, the bilateral's spatial sigma) and\n"
    "                      --denoise-level L (bilateral colour sigma, default 40)\n"
    "  --denoise-min-noise N  denoise only frames with noise of at least N levels after the\n"
    "                      gains (estimated per frame; default 0: every frame)\n"
    "  (photo-arena-dim reads with --white-balance gray_world --target-mean 110\n"
    "   --denoise bilateral --denoise-px 2: docs/detector.md)\n";

// If args[i] is a detector option, applies it (consuming its value) and returns true.
bool parse_detector_option(const Args& args, std::size_t& i, DetectorConfig& config);

// The configuration checked (ranges: std::invalid_argument naming the key) with its default
// model and labels files (models/...) found in the data places (semvtr/datafiles/data_files.hpp);
// files the user named are kept as given. Throws DataFileNotFound listing the places tried.
DetectorConfig checked_detector_config(const DetectorConfig& config);

// The value after option args[i] (consumed); throws std::invalid_argument naming the option
// when there is none or it is not a number.
const std::string& option_value(const Args& args, std::size_t& i);
int int_value(const Args& args, std::size_t& i);
// A JSON file's contents; std::invalid_argument naming the file when it cannot be read or parsed.
nlohmann::json read_json_file(const std::string& file);
double number_value(const Args& args, std::size_t& i);

}  // namespace semvtr::app
