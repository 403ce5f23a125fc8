#include <array>
#include <set>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

#include "semvtr/detector/detector.hpp"

namespace semvtr {
namespace {

using nlohmann::json;

// The fields are listed once; saving and loading both walk this list.
template <class Config, class Fn> void visit(Config& c, Fn&& f) {
  f("kind", c.kind);
  f("model_path", c.model_path);
  f("config_path", c.config_path);
  f("labels_path", c.labels_path);
  f("input_width", c.input_width);
  f("input_height", c.input_height);
  f("confidence_threshold", c.confidence_threshold);
  f("nms_iou", c.nms_iou);
  f("max_detections", c.max_detections);
  f("ignore_classes", c.ignore_classes);
  f("cuda", c.cuda);
  f("tile_px", c.tile_px);
  f("tile_center_y", c.tile_center_y);
  f("tile_count", c.tile_count);
}

constexpr std::array<std::pair<DetectorKind, const char*>, 3> kKindNames = {{
    {DetectorKind::ssd_onnx, "ssd_onnx"},
    {DetectorKind::nanodet_onnx, "nanodet_onnx"},
    {DetectorKind::yolo_darknet, "yolo_darknet"},
}};

json value_to_json(const DetectorKind& k) { return kind_name(k); }
template <class T> json value_to_json(const T& v) { return v; }

[[noreturn]] void bad(const std::string& key, const std::string& what) {
  throw std::invalid_argument("configuration key 'detector." + key + "': " + what);
}

void read_value(const json& j, const std::string& key, DetectorKind& out) {
  for (const auto& [kind, name] : kKindNames)
    if (j == name) {
      out = kind;
      return;
    }
  bad(key, "expected \"ssd_onnx\", \"nanodet_onnx\" or \"yolo_darknet\", got " + j.dump());
}
void read_value(const json& j, const std::string& key, std::string& out) {
  if (!j.is_string()) bad(key, "expected a string, got " + j.dump());
  out = j.get<std::string>();
}
void read_value(const json& j, const std::string& key, bool& out) {
  if (!j.is_boolean()) bad(key, "expected true or false, got " + j.dump());
  out = j.get<bool>();
}
void read_value(const json& j, const std::string& key, int& out) {
  if (!j.is_number_integer()) bad(key, "expected an integer, got " + j.dump());
  out = j.get<int>();
}
void read_value(const json& j, const std::string& key, float& out) {
  if (!j.is_number()) bad(key, "expected a number, got " + j.dump());
  out = j.get<float>();
}
void read_value(const json& j, const std::string& key, std::vector<std::string>& out) {
  const auto all_strings = [&] {
    for (const auto& e : j)
      if (!e.is_string()) return false;
    return true;
  };
  if (!j.is_array() || !all_strings()) bad(key, "expected an array of strings, got " + j.dump());
  out = j.get<std::vector<std::string>>();
}

void check_ranges(const DetectorConfig& c) {
  if (c.input_width < 16 || c.input_height < 16) bad("input_width", "must be at least 16 pixels");
  if (c.confidence_threshold < 0 || c.confidence_threshold > 1)
    bad("confidence_threshold", "must be within 0..1");
  if (c.nms_iou <= 0 || c.nms_iou > 1) bad("nms_iou", "must be within (0, 1]");
  if (c.max_detections < 1) bad("max_detections", "must be at least 1");
  if (c.tile_px != 0 && c.tile_px < 16) bad("tile_px", "must be 0 (no tile) or at least 16 pixels");
  if (c.tile_center_y < 0 || c.tile_center_y > 1) bad("tile_center_y", "must be within 0..1");
  if (c.tile_count < 1 || c.tile_count > 4) bad("tile_count", "must be 1..4");
  if (c.kind == DetectorKind::nanodet_onnx && (c.input_width % 32 || c.input_height % 32))
    bad("input_width", "NanoDet's input must be a multiple of 32 pixels (strides 8, 16, 32)");
}

// The kind named in `j` (checked), the default kind when absent.
DetectorKind kind_of(const json& j) {
  DetectorKind kind = DetectorKind::ssd_onnx;
  if (auto it = j.find("kind"); it != j.end()) read_value(*it, "kind", kind);
  return kind;
}

}  // namespace

const char* kind_name(DetectorKind kind) {
  for (const auto& [k, name] : kKindNames)
    if (k == kind) return name;
  return "?";
}

DetectorConfig detector_defaults(DetectorKind kind) {
  DetectorConfig c;
  c.kind = kind;
  if (kind == DetectorKind::nanodet_onnx) {
    c.model_path = "models/nanodet.onnx";
    c.labels_path.clear();
    c.input_width = c.input_height = 416;
    c.confidence_threshold = 0.3f;
  }
  return c;
}

nlohmann::json to_json(const DetectorConfig& config) {
  json j = json::object();
  visit(config, [&](const char* key, const auto& field) { j[key] = value_to_json(field); });
  return j;
}

DetectorConfig detector_config_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("configuration key 'detector': expected an object");
  DetectorConfig config = detector_defaults(kind_of(j));
  std::set<std::string> known;
  visit(config, [&](const char* key, auto& field) {
    known.insert(key);
    if (auto it = j.find(key); it != j.end()) read_value(*it, key, field);
  });
  for (const auto& [key, _] : j.items())
    if (!known.count(key)) bad(key, "unknown key");
  check_ranges(config);
  return config;
}

}  // namespace semvtr
