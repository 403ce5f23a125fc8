// The lean SSD graph (the default) against the plain float graph it was rewritten from: on
// Darknet's photos and on rendered-like frames (photos as posters on flat walls, with noise),
// both find the same objects, with the same boxes and confidences. Both read a batch of images
// as they read each alone.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "detail/tile.hpp"
#include "semvtr/detector/detector.hpp"

using namespace semvtr;

namespace {

constexpr float kBoxTolerancePx = 2.0f;
constexpr float kConfidenceTolerance = 0.02f;

std::unique_ptr<Detector> ssd(const char* model) {
  DetectorConfig c;
  c.model_path = SEMVTR_SOURCE_DIR "/" + std::string(model);
  c.labels_path = SEMVTR_SOURCE_DIR "/" + c.labels_path;
  if (!std::filesystem::exists(c.model_path)) return nullptr;
  return make_detector(c);
}

struct Pair {
  std::unique_ptr<Detector> lean = ssd(kSsdLeanModel), plain = ssd(kSsdFloatModel);
  bool ready() const { return lean && plain; }
};

Pair& graphs() {
  static Pair pair;  // loading a graph takes a while: once for the program
  if (!pair.ready()) WARN("skipped: an SSD graph is absent; run `bash scripts/setup-models.sh`");
  return pair;
}

cv::Mat photo(const std::string& file) {
  cv::Mat m = cv::imread("/usr/share/darknet/data/" + file);
  REQUIRE_FALSE(m.empty());
  return m;
}

// An 856x480 frame like the simulator's: a wall and a floor in flat colours, `posters` photos
// pasted at the given heights, then Gaussian sensor noise (sigma 4 levels, fixed seed).
cv::Mat rendered(const std::vector<std::pair<std::string, int>>& posters, unsigned seed) {
  cv::Mat frame(480, 856, CV_8UC3, cv::Scalar(170, 180, 190));
  frame.rowRange(300, 480).setTo(cv::Scalar(90, 100, 110));
  int x = 20;
  for (const auto& [file, height] : posters) {
    const cv::Mat p = photo(file);
    cv::Mat scaled;
    cv::resize(p, scaled, cv::Size(p.cols * height / p.rows, height), 0, 0, cv::INTER_AREA);
    scaled.copyTo(frame(cv::Rect(x, 60, scaled.cols, scaled.rows)));
    x += scaled.cols + 20;
  }
  cv::Mat noise(frame.size(), CV_16SC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0, 4);
  cv::Mat noisy;
  frame.convertTo(noisy, CV_16SC3);
  noisy += noise;
  noisy.convertTo(frame, CV_8UC3);
  return frame;
}

bool same(const Detection& a, const Detection& b) {
  return a.class_name == b.class_name && std::abs(a.confidence - b.confidence) <= kConfidenceTolerance &&
         std::abs(a.box.x1 - b.box.x1) <= kBoxTolerancePx && std::abs(a.box.y1 - b.box.y1) <= kBoxTolerancePx &&
         std::abs(a.box.x2 - b.box.x2) <= kBoxTolerancePx && std::abs(a.box.y2 - b.box.y2) <= kBoxTolerancePx;
}

// Every detection of `from` clear of the threshold (by the tolerance, so that rounding cannot
// decide it) has its like in `in`.
void each_found_in(const std::vector<Detection>& from, const std::vector<Detection>& in, float threshold,
                   const char* what) {
  for (const auto& d : from) {
    if (d.confidence < threshold + kConfidenceTolerance) continue;
    INFO(what << ": " << d.class_name << " " << d.confidence << " at " << d.box.x1 << "," << d.box.y1 << " - "
              << d.box.x2 << "," << d.box.y2);
    CHECK(std::any_of(in.begin(), in.end(), [&](const Detection& o) { return same(d, o); }));
  }
}

void check_same_detections(const cv::Mat& frame, std::size_t at_least) {
  Pair& g = graphs();
  if (!g.ready()) return;
  const auto lean = g.lean->detect(frame);
  const auto plain = g.plain->detect(frame);
  const float threshold = DetectorConfig{}.confidence_threshold;
  CHECK(lean.size() >= at_least);  // the comparison is not vacuous
  each_found_in(lean, plain, threshold, "lean graph, not the float graph");
  each_found_in(plain, lean, threshold, "float graph, not the lean graph");
}

}  // namespace

TEST_CASE("the lean SSD graph finds what the float graph finds on Darknet's photos") {
  for (const char* file : {"dog.jpg", "person.jpg", "giraffe.jpg", "horses.jpg", "kite.jpg", "eagle.jpg"}) {
    INFO(file);
    check_same_detections(photo(file), 1);
  }
}

TEST_CASE("the lean SSD graph finds what the float graph finds on rendered-like frames") {
  SECTION("three posters of a room's height") {
    check_same_detections(rendered({{"dog.jpg", 200}, {"person.jpg", 180}, {"giraffe.jpg", 200}}, 1), 2);
  }
  SECTION("small far posters") {
    check_same_detections(rendered({{"horses.jpg", 110}, {"dog.jpg", 90}, {"eagle.jpg", 80}, {"person.jpg", 100}}, 2),
                          1);
  }
  SECTION("a darker room") {
    cv::Mat dim;
    rendered({{"dog.jpg", 230}, {"person.jpg", 200}}, 3).convertTo(dim, -1, 0.5, 0);
    check_same_detections(dim, 1);
  }
}

TEST_CASE("the SSD graphs read a frame and its two tiles in one batch as they read each alone") {
  cv::Mat frame;
  cv::resize(photo("dog.jpg"), frame, cv::Size(856, 480), 0, 0, cv::INTER_AREA);
  std::vector<cv::Mat> images{frame};
  for (const auto& r : detail::tile_row(frame.cols, frame.rows, 300, 2, 0.5f))
    images.push_back(frame(cv::Rect(r.x, r.y, r.width, r.height)));
  for (const char* model : {kSsdLeanModel, kSsdFloatModel}) {
    INFO(model);
    const std::string path = SEMVTR_SOURCE_DIR "/" + std::string(model);
    if (!std::filesystem::exists(path)) {
      WARN("skipped: " << path << " is absent; run `bash scripts/setup-models.sh`");
      continue;
    }
    cv::dnn::Net net = cv::dnn::readNetFromONNX(path);
    const std::vector<std::string> names{"boxes", "scores"};
    const auto read = [&](const cv::Mat& blob) {
      std::vector<cv::Mat> out;
      net.setInput(blob);
      net.forward(out, names);
      for (cv::Mat& m : out) m = m.clone();  // the net's own buffers: the next pass may reuse them
      return out;
    };
    const double scale = 1.0 / 127.5;
    const cv::Size input(300, 300);
    const cv::Scalar mean = cv::Scalar::all(127.5);
    std::vector<cv::Mat> batch;
    INFO("an error here: the graph predates batches; run `bash scripts/setup-models.sh`");
    REQUIRE_NOTHROW(batch = read(cv::dnn::blobFromImages(images, scale, input, mean, true, false)));
    for (int i = 0; i < 3; ++i) {
      auto alone = read(cv::dnn::blobFromImage(images[std::size_t(i)], scale, input, mean, true, false));
      for (std::size_t o = 0; o < names.size(); ++o) {
        INFO("image " << i << ", output " << names[o]);
        REQUIRE(batch[o].size[0] == 3);
        const cv::Mat one(alone[o].size[1], alone[o].size[2], CV_32F, batch[o].ptr<float>(i));
        const cv::Mat each(alone[o].size[1], alone[o].size[2], CV_32F, alone[o].ptr<float>());
        CHECK(cv::norm(one, each, cv::NORM_INF) <= 1e-5);
      }
    }
  }
}
