#include <set>
#include <stdexcept>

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
}

json value_to_json(const DetectorKind& k) {
  return k == DetectorKind::ssd_onnx ? "ssd_onnx" : "yolo_darknet";
}
template <class T> json value_to_json(const T& v) { return v; }

[[noreturn]] void bad(const std::string& key, const std::string& what) {
  throw std::invalid_argument("configuration key 'detector." + key + "': " + what);
}

void read_value(const json& j, const std::string& key, DetectorKind& out) {
  if (j == "ssd_onnx") out = DetectorKind::ssd_onnx;
  else if (j == "yolo_darknet") out = DetectorKind::yolo_darknet;
  else bad(key, "expected \"ssd_onnx\" or \"yolo_darknet\", got " + j.dump());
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
}

}  // namespace

nlohmann::json to_json(const DetectorConfig& config) {
  json j = json::object();
  visit(config, [&](const char* key, const auto& field) { j[key] = value_to_json(field); });
  return j;
}

DetectorConfig detector_config_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("configuration key 'detector': expected an object");
  DetectorConfig config;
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
