#include <array>
#include <utility>

#include <nlohmann/json.hpp>

#include "semvtr/core/json_reader.hpp"
#include "semvtr/detector/detector.hpp"

namespace semvtr {
namespace {

using nlohmann::json;

constexpr std::array<std::pair<DetectorKind, const char*>, 3> kKindNames = {{
    {DetectorKind::ssd_onnx, "ssd_onnx"},
    {DetectorKind::nanodet_onnx, "nanodet_onnx"},
    {DetectorKind::yolo_darknet, "yolo_darknet"},
}};
constexpr std::array<std::pair<Denoise, const char*>, 4> kDenoiseNames = {{{Denoise::off, "off"},
                                                                           {Denoise::gaussian, "gaussian"},
                                                                           {Denoise::median, "median"},
                                                                           {Denoise::bilateral, "bilateral"}}};
constexpr std::array<std::pair<WhiteBalance, const char*>, 3> kWhiteBalanceNames = {
    {{WhiteBalance::off, "off"}, {WhiteBalance::gray_world, "gray_world"}, {WhiteBalance::percentile, "percentile"}}};
constexpr Range kPixels = Range::at_least(16);

// The fields are listed once, with the values a number may take; saving and loading both walk
// this list.
template <class Config, class Fn> void visit(Config& c, Fn&& f) {
  f("kind", c.kind, kKindNames);
  f("model_path", c.model_path);
  f("config_path", c.config_path);
  f("labels_path", c.labels_path);
  f("input_width", c.input_width, kPixels);
  f("input_height", c.input_height, kPixels);
  f("confidence_threshold", c.confidence_threshold, Range::within(0, 1));
  f("landmark_confidence", c.landmark_confidence, Range::within(0, 1).because("0: confidence_threshold"));
  f("nms_iou", c.nms_iou, Range::above(0, 1));
  f("max_detections", c.max_detections, Range::at_least(1));
  f("ignore_classes", c.ignore_classes);
  f("cuda", c.cuda);
  f("tile_px", c.tile_px, Range::at_least(0));
  f("tile_center_y", c.tile_center_y, Range::within(0, 1));
  f("tile_count", c.tile_count, Range::within(1, 4));
  f("denoise", c.denoise, kDenoiseNames);
  f("denoise_px", c.denoise_px, Range::within(0.5, 5));
  f("denoise_level", c.denoise_level, Range::within(0, 255));
  f("denoise_min_noise", c.denoise_min_noise, Range::within(0, 255));
  f("white_balance", c.white_balance, kWhiteBalanceNames);
  f("white_percentile", c.white_percentile, Range::within(50, 100));
  f("target_mean", c.target_mean, Range::within(0, 255));
}

template <class E, std::size_t N> const char* name_of(E value, const std::array<std::pair<E, const char*>, N>& names) {
  for (const auto& [v, name] : names)
    if (v == value) return name;
  return "?";
}

json value_to_json(const DetectorKind& k) { return kind_name(k); }
json value_to_json(const Denoise& d) { return name_of(d, kDenoiseNames); }
json value_to_json(const WhiteBalance& w) { return name_of(w, kWhiteBalanceNames); }
template <class T> json value_to_json(const T& v) { return v; }

void check(const JsonReader& r, const DetectorConfig& c) {
  r.check(c.tile_px == 0 || c.tile_px >= 16, "tile_px", "must be 0 (no tile) or at least 16 pixels");
  r.check(c.kind != DetectorKind::nanodet_onnx || (c.input_width % 32 == 0 && c.input_height % 32 == 0), "input_width",
          "NanoDet's input must be a multiple of 32 pixels (strides 8, 16, 32)");
}

}  // namespace

const char* kind_name(DetectorKind kind) { return name_of(kind, kKindNames); }

DetectorConfig detector_defaults(DetectorKind kind) {
  DetectorConfig c;
  c.kind = kind;
  if (kind == DetectorKind::nanodet_onnx) {
    c.model_path = "models/nanodet.onnx";
    c.labels_path.clear();
    c.input_width = c.input_height = 416;
    c.confidence_threshold = 0.3f;
    c.landmark_confidence = 0;  // its scores run lower: what passes its threshold is a landmark
  }
  return c;
}

float landmark_floor(const DetectorConfig& config) {
  return config.landmark_confidence > 0 ? config.landmark_confidence : config.confidence_threshold;
}

nlohmann::json to_json(const DetectorConfig& config) {
  json j = json::object();
  visit(config, [&](const char* key, const auto& field, const auto&...) { j[key] = value_to_json(field); });
  return j;
}

DetectorConfig detector_config_from_json(const nlohmann::json& j) {
  const JsonReader r(j, "detector");
  r.object();
  DetectorKind kind = DetectorKind::ssd_onnx;  // the kind chooses the defaults of the other keys
  r.read("kind", kind, kKindNames);
  DetectorConfig config = detector_defaults(kind);
  visit(config, [&](const char* key, auto& field, const auto&... how) { r.read(key, field, how...); });
  r.reject_unknown();
  check(r, config);
  return config;
}

}  // namespace semvtr
