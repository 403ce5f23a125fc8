#include "options.hpp"

#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "semvtr/datafiles/data_files.hpp"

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
  if (value == "ssd")
    c = detector_defaults(DetectorKind::ssd_onnx);
  else if (value == "ssd-float") {
    c = detector_defaults(DetectorKind::ssd_onnx);
    c.model_path = kSsdFloatModel;
  } else if (value == "nanodet")
    c = detector_defaults(DetectorKind::nanodet_onnx);
  else
    c.model_path = value;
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

// The files the built-in kinds name, relative to a data place (the user's own are used as given).
bool is_default_file(const std::string& path) {
  const DetectorConfig ssd = detector_defaults(DetectorKind::ssd_onnx);
  const DetectorConfig nanodet = detector_defaults(DetectorKind::nanodet_onnx);
  return !path.empty() && (path == ssd.model_path || path == kSsdFloatModel || path == ssd.labels_path ||
                           path == nanodet.model_path || path == nanodet.labels_path);
}

void find_default_file(std::string& path, const char* what) {
  if (!is_default_file(path)) return;
  path = find_data_file(path, what,
                        "run `bash scripts/setup-models.sh` in the checkout (then `cmake --install`), set "
                        "SEMVTR_DATA_DIR to a folder holding models/, or give the file (--model FILE, --labels FILE)")
             .string();
}

// A named choice of the detector's JSON (`key`, e.g. "denoise") set from an option's value: the
// JSON reader knows the names and says which are allowed.
template <class T>
void set_choice(const Args& args, std::size_t& i, const char* key, T DetectorConfig::*field, DetectorConfig& c) {
  const std::string& option = args[i];
  const std::string& value = option_value(args, i);
  try {
    c.*field = detector_config_from_json(nlohmann::json{{key, value}}).*field;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(option + ": " + e.what());
  }
}

}  // namespace

DetectorConfig checked_detector_config(const DetectorConfig& config) {
  DetectorConfig c = detector_config_from_json(to_json(config));
  find_default_file(c.model_path, "detector model");
  find_default_file(c.labels_path, "detector labels");
  return c;
}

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
  if (a == "--model")
    set_model(option_value(args, i), config);
  else if (a == "--labels")
    config.labels_path = option_value(args, i);
  else if (a == "--darknet-cfg") {
    config.kind = DetectorKind::yolo_darknet;
    config.config_path = option_value(args, i);
  } else if (a == "--size")
    parse_size(option_value(args, i), config);
  else if (a == "--threshold")
    config.confidence_threshold = float(number_value(args, i));
  else if (a == "--landmark-confidence")
    config.landmark_confidence = float(number_value(args, i));
  else if (a == "--tile")
    config.tile_px = int_value(args, i);
  else if (a == "--tiles")
    config.tile_count = int_value(args, i);
  else if (a == "--tile-center-y")
    config.tile_center_y = float(number_value(args, i));
  else if (a == "--denoise")
    set_choice(args, i, "denoise", &DetectorConfig::denoise, config);
  else if (a == "--denoise-px")
    config.denoise_px = float(number_value(args, i));
  else if (a == "--denoise-level")
    config.denoise_level = float(number_value(args, i));
  else if (a == "--denoise-min-noise")
    config.denoise_min_noise = float(number_value(args, i));
  else if (a == "--white-balance")
    set_choice(args, i, "white_balance", &DetectorConfig::white_balance, config);
  else if (a == "--white-percentile")
    config.white_percentile = float(number_value(args, i));
  else if (a == "--target-mean")
    config.target_mean = float(number_value(args, i));
  else
    return false;
  return true;
}

nlohmann::json read_json_file(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument("cannot open '" + file + "'");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(file + ": not valid JSON: " + e.what());
  }
}

}  // namespace semvtr::app
