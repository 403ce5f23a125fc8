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

const char* const kYoloV3Head =
    "[yolo]\nmask=0,1,2\nanchors=16,16, 32,16, 16,32\n"
    "classes=80\nnum=3\n";
const char* const kYoloV2Head =
    "[region]\nanchors=1,1\nbias_match=1\nclasses=80\ncoords=4\n"
    "num=1\nsoftmax=1\n";

// A 1x1 linear convolution: its input channels and biases (one per filter).
struct Conv {
  int inputs;
  std::vector<float> biases;
};

std::string conv_cfg(const Conv& c) {
  return "[convolutional]\nfilters=" + std::to_string(c.biases.size()) +
         "\nsize=1\nstride=1\npad=0\nactivation=linear\n\n";
}

struct TinyNet {
  std::filesystem::path dir;
  DetectorConfig config;

  // [net] 64x64, max-pooled to 2x2, then `layers` (cfg text) whose convolutions are `convs`
  // in order; conv weights are zero or, with `random_weights`, normally distributed.
  TinyNet(const std::string& name, const std::string& layers, const std::vector<Conv>& convs,
          bool random_weights = false) {
    dir = std::filesystem::temp_directory_path() / ("semvtr-yolo-test-" + name);
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "net.cfg") << "[net]\nwidth=64\nheight=64\nchannels=3\n\n"
                                   << "[maxpool]\nsize=32\nstride=32\n\n"
                                   << layers;
    std::ofstream w(dir / "net.weights", std::ios::binary);
    const std::int32_t version[3] = {0, 2, 0};
    const std::uint64_t seen = 0;
    w.write(reinterpret_cast<const char*>(version), sizeof version);
    w.write(reinterpret_cast<const char*>(&seen), sizeof seen);
    std::mt19937 rng(7);
    std::normal_distribution<float> normal(0.0f, 1.0f);
    for (const auto& c : convs) {
      std::vector<float> weights(c.biases.size() * static_cast<std::size_t>(c.inputs), 0.0f);
      if (random_weights)
        for (auto& x : weights) x = normal(rng);
      w.write(reinterpret_cast<const char*>(c.biases.data()), std::streamsize(c.biases.size() * 4));
      w.write(reinterpret_cast<const char*>(weights.data()), std::streamsize(weights.size() * 4));
    }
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

// One convolution straight into `head`.
TinyNet single_conv_net(const std::string& name, const char* head, std::vector<float> biases,
                        bool random_weights = false) {
  const Conv conv{3, std::move(biases)};
  return TinyNet(name, conv_cfg(conv) + head, {conv}, random_weights);
}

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
  TinyNet net = single_conv_net("v3", kYoloV3Head, head_biases(3, 16));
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
  TinyNet net = single_conv_net("v2", kYoloV2Head, head_biases(1, 3));
  const auto det = make_detector(net.config)->detect(kFrame);
  REQUIRE(det.size() == 4u);
  for (const auto& d : det) {
    CHECK(d.class_name == "motorcycle");  // "motorbike" in the labels file
    CHECK(d.box.width() == Approx(100));  // one cell of a 2x2 grid
    CHECK(d.box.height() == Approx(50));
  }
}

TEST_CASE("YOLO v4-tiny constructs: a grouped route and a scale_x_y head") {
  // conv (8 filters) -> route keeping the second half of its channels -> conv -> yolo.
  const Conv split{3, std::vector<float>(8, 0.0f)};
  const Conv head{4, head_biases(3, 2)};
  const std::string layers = conv_cfg(split) + "[route]\nlayers=-1\ngroups=2\ngroup_id=1\n\n" + conv_cfg(head) +
                             kYoloV3Head + "scale_x_y=1.05\n";
  TinyNet net("v4-tiny", layers, {split, head});
  const auto det = make_detector(net.config)->detect(kFrame);
  REQUIRE(det.size() == 4u);
  for (const auto& d : det) {
    CHECK(d.class_name == "car");
    // scale_x_y maps sigmoid(0) = 0.5 to 0.5 * 1.05 - 0.025 = 0.5: still the cell centre.
    CHECK((d.box.center_x() == Approx(50) || d.box.center_x() == Approx(150)));
    CHECK(d.box.width() == Approx(50));
  }
}

TEST_CASE("ignored classes are not reported") {
  TinyNet net = single_conv_net("ignore", kYoloV3Head, head_biases(3, 16));
  net.config.ignore_classes = {"dog"};
  CHECK(make_detector(net.config)->detect(kFrame).empty());
}

TEST_CASE("a YOLO network with random weights loads and reports boxes inside the frame") {
  TinyNet net = single_conv_net("random", kYoloV3Head, std::vector<float>(3 * kRow, 0.5f), true);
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
  TinyNet net = single_conv_net("bad-frame", kYoloV3Head, head_biases(3, 16));
  auto detector = make_detector(net.config);
  CHECK_THROWS_AS(detector->detect(cv::Mat()), std::invalid_argument);
  CHECK_THROWS_AS(detector->detect(cv::Mat(10, 10, CV_32FC1)), std::invalid_argument);
}
