#include "options.hpp"

#include <stdexcept>

namespace semvtr::app {
namespace {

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

// "ssd" / "ssd-float" / "nanodet": that model's defaults; anything else is the model file.
void set_model(const std::string& value, DetectorConfig& c) {
  if (value == "ssd") c = detector_defaults(DetectorKind::ssd_onnx);
  else if (value == "ssd-float") {
    c = detector_defaults(DetectorKind::ssd_onnx);
    c.model_path = kSsdFloatModel;
  } else if (value == "nanodet") c = detector_defaults(DetectorKind::nanodet_onnx);
  else c.model_path = value;
}

template <class Parse> auto parsed_value(const Args& args, std::size_t& i, Parse parse) {
  const std::string& option = args[i];
  const std::string& value = option_value(args, i);
  try {
    std::size_t used = 0;
    const auto v = parse(value, &used);
    if (used == value.size()) return v;
  } catch (const std::logic_error&) {
  }
  throw std::invalid_argument(option + " expects a number, got '" + value + "'");
}

}  // namespace

const std::string& option_value(const Args& args, std::size_t& i) {
  if (i + 1 >= args.size()) throw std::invalid_argument(args[i] + " needs a value");
  return args[++i];
}

int int_value(const Args& args, std::size_t& i) {
  return parsed_value(args, i, [](const std::string& s, std::size_t* n) { return std::stoi(s, n); });
}

double number_value(const Args& args, std::size_t& i) {
  return parsed_value(args, i, [](const std::string& s, std::size_t* n) { return std::stod(s, n); });
}

bool parse_detector_option(const Args& args, std::size_t& i, DetectorConfig& config) {
  const std::string& a = args[i];
  if (a == "--model") set_model(option_value(args, i), config);
  else if (a == "--labels") config.labels_path = option_value(args, i);
  else if (a == "--darknet-cfg") {
    config.kind = DetectorKind::yolo_darknet;
    config.config_path = option_value(args, i);
  } else if (a == "--size") parse_size(option_value(args, i), config);
  else if (a == "--threshold") config.confidence_threshold = float(number_value(args, i));
  else if (a == "--tile") config.tile_px = int_value(args, i);
  else if (a == "--tiles") config.tile_count = int_value(args, i);
  else if (a == "--tile-center-y") config.tile_center_y = float(number_value(args, i));
  else return false;
  return true;
}

}  // namespace semvtr::app
