// DetectorConfig from JSON, and what a user is told when a model file is missing.

#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "semvtr/detector/detector.hpp"
#include "semvtr/detector/mission_filter.hpp"

using namespace semvtr;
using nlohmann::json;

TEST_CASE("DetectorConfig survives a JSON round trip") {
  DetectorConfig c;
  c.kind = DetectorKind::yolo_darknet;
  c.config_path = "yolov4-tiny.cfg";
  c.nms_iou = 0.3f;
  c.ignore_classes = {"person"};
  c.tile_px = 300;
  c.tile_center_y = 0.6f;
  const DetectorConfig back = detector_config_from_json(to_json(c));
  CHECK(back.tile_px == 300);
  CHECK(back.tile_center_y == 0.6f);
  CHECK(back.kind == DetectorKind::yolo_darknet);
  CHECK(back.config_path == "yolov4-tiny.cfg");
  CHECK(back.nms_iou == 0.3f);
  CHECK(back.ignore_classes == std::vector<std::string>{"person"});
}

TEST_CASE("missing JSON keys keep the documented defaults") {
  const DetectorConfig c = detector_config_from_json(json{{"confidence_threshold", 0.6}});
  CHECK(c.kind == DetectorKind::ssd_onnx);
  CHECK(c.model_path == "models/ssd_mobilenet_v2_coco_lean.onnx");
  CHECK(c.input_width == 300);
  CHECK(c.confidence_threshold == 0.6f);
}

TEST_CASE("kind nanodet_onnx brings NanoDet's defaults, and given keys still win") {
  const DetectorConfig c = detector_config_from_json(json{{"kind", "nanodet_onnx"}});
  CHECK(c.kind == DetectorKind::nanodet_onnx);
  CHECK(c.model_path == "models/nanodet.onnx");
  CHECK(c.labels_path.empty());
  CHECK(c.input_width == 416);
  CHECK(c.input_height == 416);
  CHECK(c.confidence_threshold == 0.3f);
  const DetectorConfig small =
      detector_config_from_json(json{{"kind", "nanodet_onnx"}, {"input_width", 320}, {"input_height", 320}});
  CHECK(small.input_width == 320);
  CHECK(small.model_path == "models/nanodet.onnx");
  CHECK(detector_config_from_json(to_json(small)).input_height == 320);
}

TEST_CASE("the SSD's landmarks start at the paper's 0.55 whatever its threshold") {
  DetectorConfig ssd = detector_defaults(DetectorKind::ssd_onnx);
  CHECK(ssd.confidence_threshold == 0.4f);
  CHECK(landmark_floor(ssd) == 0.55f);
  ssd.confidence_threshold = 0.3f;
  CHECK(landmark_floor(ssd) == 0.55f);
}

TEST_CASE("NanoDet's landmarks start at its own threshold and follow a threshold the user gives") {
  DetectorConfig nanodet = detector_defaults(DetectorKind::nanodet_onnx);
  CHECK(landmark_floor(nanodet) == 0.3f);
  nanodet.confidence_threshold = 0.25f;
  CHECK(landmark_floor(nanodet) == 0.25f);
  nanodet.landmark_confidence = 0.45f;
  CHECK(landmark_floor(nanodet) == 0.45f);
}

TEST_CASE("landmark_confidence survives a JSON round trip and a bad value names its key") {
  const DetectorConfig nanodet = detector_config_from_json(json{{"kind", "nanodet_onnx"}});
  CHECK(nanodet.landmark_confidence == 0);
  DetectorConfig c;
  c.landmark_confidence = 0.35f;
  CHECK(detector_config_from_json(to_json(c)).landmark_confidence == 0.35f);
  CHECK_THROWS_WITH(detector_config_from_json(json{{"landmark_confidence", 1.5}}),
                    Catch::Contains("detector.landmark_confidence"));
}

TEST_CASE("the mission's filter keeps what the detector calls a landmark") {
  const Config mission;
  CHECK(mission.filter.min_confidence == 0.55f);
  const DetectorConfig nanodet = detector_defaults(DetectorKind::nanodet_onnx);
  CHECK(with_landmark_floor(mission, nanodet, nullptr).filter.min_confidence == 0.3f);
  CHECK(with_landmark_floor(mission, detector_defaults(DetectorKind::ssd_onnx), nullptr).filter.min_confidence ==
        0.55f);
  // A configuration that sets other filter keys leaves the floor to the detector.
  const json other = {{"filter", {{"ignore_classes", json::array()}}}};
  CHECK(with_landmark_floor(apply_config_patch(mission, other), nanodet, other).filter.min_confidence == 0.3f);
}

TEST_CASE("a configuration that sets filter.min_confidence wins over the detector's floor") {
  const json given = {{"filter", {{"min_confidence", 0.5}}}};
  const Config mission = apply_config_patch(Config{}, given);
  CHECK(with_landmark_floor(mission, detector_defaults(DetectorKind::nanodet_onnx), given).filter.min_confidence ==
        0.5f);
}

TEST_CASE("NanoDet's input must be a multiple of its largest stride") {
  CHECK_THROWS_WITH(detector_config_from_json(json{{"kind", "nanodet_onnx"}, {"input_width", 400}}),
                    Catch::Contains("detector.input_width") && Catch::Contains("32"));
}

TEST_CASE("a missing NanoDet model says which command fetches it") {
  DetectorConfig c = detector_defaults(DetectorKind::nanodet_onnx);
  c.model_path = "/nonexistent/nanodet.onnx";
  CHECK_THROWS_WITH(make_detector(c),
                    Catch::Contains("bash scripts/setup-models.sh") && Catch::Contains("/nonexistent/nanodet.onnx"));
}

TEST_CASE("an unknown key, a wrong type or a bad value names the key") {
  CHECK_THROWS_WITH(detector_config_from_json(json{{"nms", 0.5}}), Catch::Contains("detector.nms"));
  CHECK_THROWS_WITH(detector_config_from_json(json{{"kind", "rcnn"}}), Catch::Contains("detector.kind"));
  CHECK_THROWS_WITH(detector_config_from_json(json{{"input_width", "300"}}), Catch::Contains("detector.input_width"));
  CHECK_THROWS_WITH(detector_config_from_json(json{{"nms_iou", 0}}), Catch::Contains("detector.nms_iou"));
  CHECK_THROWS_WITH(detector_config_from_json(json{{"tile_px", 8}}), Catch::Contains("detector.tile_px"));
  CHECK_THROWS_WITH(detector_config_from_json(json{{"tile_center_y", 1.5}}), Catch::Contains("detector.tile_center_y"));
}

TEST_CASE("the corrections before the network are off by default and survive a round trip") {
  const DetectorConfig d;
  CHECK(d.denoise == Denoise::off);
  CHECK(d.white_balance == WhiteBalance::off);
  CHECK(d.target_mean == 0);
  DetectorConfig c;
  c.denoise = Denoise::bilateral;
  c.denoise_px = 2;
  c.denoise_level = 40;
  c.denoise_min_noise = 5;
  c.white_balance = WhiteBalance::gray_world;
  c.target_mean = 110;
  const json j = to_json(c);
  CHECK(j.at("denoise") == "bilateral");
  CHECK(j.at("white_balance") == "gray_world");
  const DetectorConfig back = detector_config_from_json(j);
  CHECK(back.denoise == Denoise::bilateral);
  CHECK(back.denoise_px == 2);
  CHECK(back.denoise_level == 40);
  CHECK(back.denoise_min_noise == 5);
  CHECK(back.white_balance == WhiteBalance::gray_world);
  CHECK(back.target_mean == 110);
}

TEST_CASE("a bad correction value names its key") {
  CHECK_THROWS_WITH(detector_config_from_json(json{{"denoise", "blur"}}),
                    Catch::Contains("detector.denoise") && Catch::Contains("bilateral"));
  CHECK_THROWS_WITH(detector_config_from_json(json{{"white_balance", "auto"}}),
                    Catch::Contains("detector.white_balance") && Catch::Contains("gray_world"));
  CHECK_THROWS_WITH(detector_config_from_json(json{{"denoise_px", 0}}), Catch::Contains("detector.denoise_px"));
  CHECK_THROWS_WITH(detector_config_from_json(json{{"denoise_level", -1}}), Catch::Contains("detector.denoise_level"));
  CHECK_THROWS_WITH(detector_config_from_json(json{{"denoise_min_noise", 300}}),
                    Catch::Contains("detector.denoise_min_noise"));
  CHECK_THROWS_WITH(detector_config_from_json(json{{"target_mean", 256}}), Catch::Contains("detector.target_mean"));
  CHECK_THROWS_WITH(detector_config_from_json(json{{"target_mean", "bright"}}),
                    Catch::Contains("detector.target_mean"));
}

TEST_CASE("a missing SSD model says which command fetches it") {
  DetectorConfig c;
  c.model_path = "/nonexistent/ssd.onnx";
  CHECK_THROWS_AS(make_detector(c), DetectorError);
  CHECK_THROWS_WITH(make_detector(c),
                    Catch::Contains("bash scripts/setup-models.sh") && Catch::Contains("/nonexistent/ssd.onnx"));
}

TEST_CASE("missing Darknet files say that YOLO weights are brought by the user") {
  DetectorConfig c;
  c.kind = DetectorKind::yolo_darknet;
  c.config_path = "/nonexistent/yolo.cfg";
  CHECK_THROWS_WITH(make_detector(c),
                    Catch::Contains("/nonexistent/yolo.cfg") && Catch::Contains("detector.config_path"));
}

TEST_CASE("a model file that is not a network raises DetectorError, not a crash") {
  const auto dir = std::filesystem::temp_directory_path();
  std::ofstream(dir / "semvtr-not-a-model.onnx") << "this is not an ONNX graph";
  std::ofstream(dir / "semvtr-labels.txt") << "person\n";
  DetectorConfig c;
  c.model_path = (dir / "semvtr-not-a-model.onnx").string();
  c.labels_path = (dir / "semvtr-labels.txt").string();
  CHECK_THROWS_AS(make_detector(c), DetectorError);
  std::filesystem::remove(dir / "semvtr-not-a-model.onnx");
  std::filesystem::remove(dir / "semvtr-labels.txt");
}
