// The Darknet YOLO path on tiny networks this test writes itself: a 64x64 input max-pooled to
// a 2x2 grid and one 1x1 convolution. With zero weights the convolution outputs its biases
// whatever the image, so the decoded boxes are known in closed form.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "semvtr/core/coco.hpp"
#include "semvtr/detector/detector.hpp"

using namespace semvtr;

namespace {

constexpr int kClasses = 80, kRow = 5 + kClasses;

const char* const kYoloV3Head = "[yolo]\nmask=0,1,2\nanchors=16,16, 32,16, 16,32\n"
                                "classes=80\nnum=3\n";
const char* const kYoloV2Head = "[region]\nanchors=1,1\nbias_match=1\nclasses=80\ncoords=4\n"
                                "num=1\nsoftmax=1\n";

struct TinyNet {
  std::filesystem::path dir;
  DetectorConfig config;

  // A network whose head has `boxes` boxes per cell; `biases` fills the conv layer's biases.
  TinyNet(const std::string& name, const char* head, int boxes, const std::vector<float>& biases,
          bool random_weights) {
    dir = std::filesystem::temp_directory_path() / ("semvtr-yolo-test-" + name);
    std::filesystem::create_directories(dir);
    const int filters = boxes * kRow;
    std::ofstream(dir / "net.cfg") << "[net]\nwidth=64\nheight=64\nchannels=3\n\n"
                                   << "[maxpool]\nsize=32\nstride=32\n\n"
                                   << "[convolutional]\nfilters=" << filters
                                   << "\nsize=1\nstride=1\npad=0\nactivation=linear\n\n"
                                   << head;
    std::ofstream w(dir / "net.weights", std::ios::binary);
    const std::int32_t version[3] = {0, 2, 0};
    const std::uint64_t seen = 0;
    w.write(reinterpret_cast<const char*>(version), sizeof version);
    w.write(reinterpret_cast<const char*>(&seen), sizeof seen);
    w.write(reinterpret_cast<const char*>(biases.data()), std::streamsize(biases.size() * 4));
    std::vector<float> weights(static_cast<std::size_t>(filters) * 3, 0.0f);
    std::mt19937 rng(7);
    std::normal_distribution<float> normal(0.0f, 1.0f);
    if (random_weights)
      for (auto& x : weights) x = normal(rng);
    w.write(reinterpret_cast<const char*>(weights.data()), std::streamsize(weights.size() * 4));
    w.close();
    config.kind = DetectorKind::yolo_darknet;
    config.config_path = (dir / "net.cfg").string();
    config.model_path = (dir / "net.weights").string();
    config.labels_path = (dir / "coco.names").string();
    config.input_width = config.input_height = 64;
    std::ofstream labels(config.labels_path);
    for (int i = 0; i < kClasses; ++i) labels << (i == 3 ? "motorbike" : coco_class_name(i)) << "\n";
  }
  ~TinyNet() { std::filesystem::remove_all(dir); }
};

// Biases for `boxes` boxes per cell: box 0 is a confident `label` at the anchor, others empty.
std::vector<float> head_biases(int boxes, int label) {
  std::vector<float> b(static_cast<std::size_t>(boxes * kRow), -8.0f);
  for (int k = 0; k < 4; ++k) b[static_cast<std::size_t>(k)] = 0.0f;  // tx, ty, tw, th
  b[4] = 8.0f;                                                        // objectness
  b[static_cast<std::size_t>(5 + label)] = 8.0f;
  return b;
}

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

const cv::Mat kFrame(100, 200, CV_8UC3, cv::Scalar(90, 120, 150));

}  // namespace

TEST_CASE("YOLO v3 head: one box per cell at the cell centre with the anchor's size") {
  TinyNet net("v3", kYoloV3Head, 3, head_biases(3, 16), false);
  const auto det = make_detector(net.config)->detect(kFrame);
  REQUIRE(det.size() == 4u);  // 2x2 cells
  for (const auto& d : det) {
    CHECK(d.class_name == "dog");
    CHECK(d.class_id == 16);
    CHECK(d.confidence == Approx(sigmoid(8) * sigmoid(8)).epsilon(1e-3));
    CHECK(d.box.width() == Approx(200 * 16.0 / 64));  // anchor 16 px of a 64 px input
    CHECK(d.box.height() == Approx(100 * 16.0 / 64));
    CHECK((d.box.center_x() == Approx(50) || d.box.center_x() == Approx(150)));
    CHECK((d.box.center_y() == Approx(25) || d.box.center_y() == Approx(75)));
  }
}

TEST_CASE("YOLO v2 region head: anchors in grid cells, softmax classes, Darknet names") {
  TinyNet net("v2", kYoloV2Head, 1, head_biases(1, 3), false);
  const auto det = make_detector(net.config)->detect(kFrame);
  REQUIRE(det.size() == 4u);
  for (const auto& d : det) {
    CHECK(d.class_name == "motorcycle");  // "motorbike" in the labels file
    CHECK(d.box.width() == Approx(100));  // one cell of a 2x2 grid
    CHECK(d.box.height() == Approx(50));
  }
}

TEST_CASE("ignored classes are not reported") {
  TinyNet net("ignore", kYoloV3Head, 3, head_biases(3, 16), false);
  net.config.ignore_classes = {"dog"};
  CHECK(make_detector(net.config)->detect(kFrame).empty());
}

TEST_CASE("a YOLO network with random weights loads and reports boxes inside the frame") {
  TinyNet net("random", kYoloV3Head, 3, std::vector<float>(3 * kRow, 0.5f), true);
  net.config.confidence_threshold = 0.01f;
  cv::Mat noise(120, 160, CV_8UC3);
  cv::randu(noise, 0, 255);
  const auto det = make_detector(net.config)->detect(noise);
  REQUIRE_FALSE(det.empty());
  for (const auto& d : det) {
    CHECK(d.box.x1 >= 0);
    CHECK(d.box.y1 >= 0);
    CHECK(d.box.x2 <= 160);
    CHECK(d.box.y2 <= 120);
    CHECK(d.confidence >= 0.01f);
    CHECK(d.class_id >= 0);
  }
}

TEST_CASE("a frame that is not 8-bit BGR is refused") {
  TinyNet net("bad-frame", kYoloV3Head, 3, head_biases(3, 16), false);
  auto detector = make_detector(net.config);
  CHECK_THROWS_AS(detector->detect(cv::Mat()), std::invalid_argument);
  CHECK_THROWS_AS(detector->detect(cv::Mat(10, 10, CV_32FC1)), std::invalid_argument);
}
