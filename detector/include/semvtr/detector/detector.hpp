#pragma once
// Object detectors: a camera frame in, COCO detections out.
//
// Three kinds run through OpenCV DNN on the CPU (or CUDA when OpenCV has it and the config asks):
//   ssd_onnx      SSD MobileNet V2 COCO as converted by scripts/setup-models.sh (the default),
//                 as the lean graph (the default file) or the plain float graph (kSsdFloatModel);
//   nanodet_onnx  NanoDet COCO, also converted by scripts/setup-models.sh (for comparison);
//   yolo_darknet  Darknet YOLO v2 / v3 / v4-tiny, .cfg + .weights that users bring.
// Boxes are pixels of the frame given to detect(), origin top-left, clipped to the frame.
// Classes map to COCO ids (coco.hpp) by name; a label that is not a COCO class is dropped.

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core/mat.hpp>

#include "semvtr/core/types.hpp"

namespace semvtr {

enum class DetectorKind {
  ssd_onnx,      // "ssd_onnx": raw SSD outputs `boxes` [1,N,4] + `scores` [1,N,C+1]
  nanodet_onnx,  // "nanodet_onnx": per stride 8/16/32 `scores` [1,cells,C] + GFL distributions
  yolo_darknet,  // "yolo_darknet": cv::dnn::readNetFromDarknet(config_path, model_path)
};

// The two SSD files setup-models.sh derives from the same TFLite network, with the same outputs:
// the lean graph (rewritten where OpenCV's CPU kernels are slow; the default) and the plain float
// graph (`--model ssd-float`).
inline constexpr const char* kSsdLeanModel = "models/ssd_mobilenet_v2_coco_lean.onnx";
inline constexpr const char* kSsdFloatModel = "models/ssd_mobilenet_v2_coco.onnx";

// Corrections of the frame before the network (DetectorConfig below; docs/detector.md).
enum class Denoise {
  off,        // "off"
  gaussian,   // "gaussian": a Gaussian blur of sigma denoise_px
  median,     // "median": a median of (2 denoise_px + 1)^2 pixels, denoise_px rounded
  bilateral,  // "bilateral": edge-keeping, spatial sigma denoise_px, range sigma denoise_level
};
enum class WhiteBalance {
  off,         // "off"
  gray_world,  // "gray_world": every channel's mean made the same
  percentile,  // "percentile": every channel's white_percentile level made the same
};

// The defaults are the SSD's; detector_defaults(DetectorKind::nanodet_onnx) gives NanoDet's.
struct DetectorConfig {
  DetectorKind kind = DetectorKind::ssd_onnx;
  std::string model_path = kSsdLeanModel;  // .onnx or Darknet .weights
  std::string config_path;                 // Darknet .cfg (yolo_darknet only)
  // Lines "name" (id = line) or "id name"; empty: the 80 COCO classes in order (NanoDet's).
  std::string labels_path = "models/coco_labels.txt";
  int input_width = 300;  // network input, pixels (the SSD graph: 300)
  int input_height = 300;
  float confidence_threshold = 0.4f;  // 0..1, weaker detections are dropped
  // 0..1, weaker detections are not landmarks: the mission's filter.min_confidence while this
  // detector runs (landmark_floor()); 0: confidence_threshold. A model's scores have their own
  // scale: the SSD's 0.55 is the paper's figure, NanoDet's IoU-aware scores run lower.
  float landmark_confidence = 0.55f;
  float nms_iou = 0.5f;                     // same-class boxes overlapping more are merged
  int max_detections = 100;                 // per frame, strongest first
  std::vector<std::string> ignore_classes;  // COCO names never reported
  bool cuda = false;                        // OpenCV's CUDA backend (falls back to CPU)
  // The far-field tile (0: off): a square of this many frame pixels, centred on the frame's
  // middle column at tile_center_y of its height, is read at the input size as well, and what
  // it finds that the whole frame missed joins the frame's detections. Far objects lie near
  // the middle when flying towards them and are a few pixels of a 300x300 input; the tile
  // gives them frame_width / tile_px times more. Costs a second forward pass per frame.
  int tile_px = 0;
  float tile_center_y = 0.7f;  // 0 top .. 1 bottom; below the middle, where a level camera sees the floor's far objects
  // Tiles in a row about the middle, each overlapping the next by half its side (1..4): a wider
  // band at full resolution, one more forward pass each.
  int tile_count = 1;
  // Before the network, in this order (off by default): denoise, white balance, level. A
  // camera's own pipeline does this for frames taken in other light (a dim, warm, noisy room).
  Denoise denoise = Denoise::off;
  float denoise_px = 1.0f;      // frame pixels (Gaussian sigma, median radius)
  float denoise_level = 40.0f;  // 0..255 levels (bilateral: colour sigma)
  // Denoise only frames whose noise (estimated, after the gains) is at least this, in 0..255
  // levels: a clean frame stays sharp. 0: every frame.
  float denoise_min_noise = 0;
  WhiteBalance white_balance = WhiteBalance::off;
  float white_percentile = 99.0f;  // percent of pixels darker, for "percentile"
  float target_mean = 0;           // 0: keep; else the mean level after it, 1..255
};

// A model or labels file that is missing or unreadable, or a configuration that cannot work;
// the message says what to do (e.g. which command fetches the model).
class DetectorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where the last detect() call spent its time, milliseconds of wall clock per stage.
struct StageTimes {
  double preprocess_ms = 0;  // the corrections before the network (denoise, white balance)
  double prepare_ms = 0;     // resizing and scaling the frame into the input blob
  double network_ms = 0;     // the network's forward pass
  double decode_ms = 0;      // boxes from the outputs, class mapping, NMS
};

class Detector {
 public:
  virtual ~Detector() = default;
  // Objects in an 8-bit BGR frame of any size, strongest first. Not thread-safe: one caller.
  virtual std::vector<Detection> detect(const cv::Mat& bgr) = 0;
  // What runs, e.g. "ssd_onnx models/ssd_mobilenet_v2_coco_lean.onnx 300x300 cpu".
  virtual std::string describe() const = 0;
  // The stages of the last detect() call; zeros before the first or when not measured.
  virtual StageTimes last_stage_times() const { return {}; }
};

// The defaults of a kind: the SSD's are DetectorConfig{}; NanoDet's are models/nanodet.onnx,
// the built-in COCO labels, 416x416, a threshold of 0.3 and landmarks from that threshold (its
// scores are IoU-aware, lower than the SSD's); YOLO's are the SSD's with the kind changed (users
// give the files).
DetectorConfig detector_defaults(DetectorKind kind);
// The confidence from which this detector's detections are landmarks: landmark_confidence, or
// confidence_threshold where that is 0 (it follows a user's --threshold).
float landmark_floor(const DetectorConfig& config);
// "ssd_onnx", "nanodet_onnx" or "yolo_darknet", as in the JSON.
const char* kind_name(DetectorKind kind);

// Loads the model. Throws DetectorError when a file is missing or the network does not load.
std::unique_ptr<Detector> make_detector(const DetectorConfig& config);

// JSON: every key optional (missing keys keep detector_defaults(kind)); "kind" is "ssd_onnx",
// "nanodet_onnx" or "yolo_darknet" (default "ssd_onnx"); an unknown key or a wrong type throws std::invalid_argument
// naming the key, e.g. "detector.nms_iou".
nlohmann::json to_json(const DetectorConfig& config);
DetectorConfig detector_config_from_json(const nlohmann::json& json);

}  // namespace semvtr
