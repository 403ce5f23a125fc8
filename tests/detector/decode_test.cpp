// SSD anchors and box coding, NanoDet's GFL distributions, YOLO rows, class-aware NMS and
// labels files, on hand-computed values.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "detail/decode.hpp"
#include "detail/labels.hpp"

using namespace semvtr;
using namespace semvtr::detail;

TEST_CASE("SSD MobileNet anchors for 300x300 are 19x19x3 + (10x10 + 5x5 + 3x3 + 2x2 + 1) x 6") {
  const auto anchors = ssd_anchors(300, 300);
  REQUIRE(anchors.size() == 1917u);
  // First cell of the 19x19 map: (0.1, 1), (0.2, 2), (0.2, 1/2).
  CHECK(anchors[0].y == Approx(0.5 / 19));
  CHECK(anchors[0].x == Approx(0.5 / 19));
  CHECK(anchors[0].h == Approx(0.1));
  CHECK(anchors[1].h == Approx(0.2 / std::sqrt(2.0)));
  CHECK(anchors[1].w == Approx(0.2 * std::sqrt(2.0)));
  CHECK(anchors[2].h == Approx(0.2 * std::sqrt(2.0)));
  // First box of the 10x10 map has scale 0.2 + 0.75 / 5 = 0.35; its sixth sqrt(0.35 * 0.5).
  CHECK(anchors[1083].y == Approx(0.05));
  CHECK(anchors[1083].h == Approx(0.35));
  CHECK(anchors[1088].w == Approx(std::sqrt(0.35 * 0.5)));
  // The last (1x1 map, scale 0.95, next 1.0) is centred with size sqrt(0.95).
  CHECK(anchors[1916].x == Approx(0.5));
  CHECK(anchors[1916].w == Approx(std::sqrt(0.95)));
}

TEST_CASE("generated anchors equal the converted model's quantized anchors") {
  const std::string csv = SEMVTR_SOURCE_DIR "/models/ssd_mobilenet_v2_coco.anchors.csv";
  if (!std::filesystem::exists(csv)) {
    WARN("skipped: " << csv << " is absent; run `bash scripts/setup-models.sh`");
    return;
  }
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  const auto anchors = ssd_anchors(300, 300);
  std::size_t i = 0;
  constexpr float kHalfStep = 0.00645306f / 2 + 1e-5f;  // the anchors tensor's uint8 scale
  for (; std::getline(in, line) && i < anchors.size(); ++i) {
    float y, x, h, w;
    char comma;
    std::istringstream(line) >> y >> comma >> x >> comma >> h >> comma >> w;
    INFO("anchor " << i);
    REQUIRE(std::abs(y - anchors[i].y) <= kHalfStep);
    REQUIRE(std::abs(x - anchors[i].x) <= kHalfStep);
    REQUIRE(std::abs(h - anchors[i].h) <= kHalfStep);
    REQUIRE(std::abs(w - anchors[i].w) <= kHalfStep);
  }
  CHECK(i == anchors.size());
}

TEST_CASE("a GFL distance is the mean of the softmax over its bins") {
  const float ln3 = std::log(3.0f);
  const float two[] = {0, ln3};  // p = 1/4, 3/4
  CHECK(distribution_mean(two, 2) == Approx(0.75));
  const float flat[11] = {};  // uniform over 0..10
  CHECK(distribution_mean(flat, 11) == Approx(5.0));
  const float peaked[4] = {0, 0, 0, 100};  // all of it on bin 3, no overflow
  CHECK(distribution_mean(peaked, 4) == Approx(3.0));
}

TEST_CASE("GFL cells decode around their centres, every class above the threshold") {
  const float ln3 = std::log(3.0f);
  // 2 x 1 cells of stride 8 on a 16 x 8 input, 3 classes, 2 bins per side.
  const float scores[] = {0.1f, 0.9f, 0.2f, /* cell 1 */ 0.2f, 0.1f, 0.3f};
  const float dists[] = {0, ln3, ln3, 0, 0, 0, 0, ln3,  // l 0.75, t 0.25, r 0.5, b 0.75 bins
                         0, 0,   0,   0, 0, 0, 0, 0};   // 0.5 bins each side
  const GflLevel level{scores, dists, 2, 1, 8};
  auto c = decode_gfl(level, 3, 2, 16, 8, 0.5f);
  REQUIRE(c.size() == 1u);
  CHECK(c[0].label == 1);
  CHECK(c[0].confidence == Approx(0.9));
  // Centre (4, 4); sides 6, 2, 4, 6 px.
  CHECK(c[0].box.x1 == Approx(-2.0 / 16));
  CHECK(c[0].box.y1 == Approx(2.0 / 8));
  CHECK(c[0].box.x2 == Approx(8.0 / 16));
  CHECK(c[0].box.y2 == Approx(10.0 / 8));
  c = decode_gfl(level, 3, 2, 16, 8, 0.25f);
  REQUIRE(c.size() == 2u);
  CHECK(c[1].label == 2);
  // Centre (12, 4), 4 px each side.
  CHECK(c[1].box.x1 == Approx(0.5));
  CHECK(c[1].box.y1 == Approx(0.0).margin(1e-6));
  CHECK(c[1].box.x2 == Approx(1.0));
  CHECK(c[1].box.y2 == Approx(1.0));
  // Lower still: two classes of each cell, each cell's with the same box.
  c = decode_gfl(level, 3, 2, 16, 8, 0.15f);
  REQUIRE(c.size() == 4u);
  CHECK(c[0].label == 1);
  CHECK(c[1].label == 2);
  CHECK(c[1].confidence == Approx(0.2));
  CHECK(c[1].box.x1 == Approx(-2.0 / 16));
  CHECK(c[2].label == 0);
  CHECK(c[3].label == 2);
  CHECK(c[3].box.x2 == Approx(1.0));
}

TEST_CASE("an empty labels path stands for the 80 COCO classes in order") {
  const auto map = load_label_map("");
  REQUIRE(map.size() == 80u);
  CHECK(map[0] == 0);
  CHECK(map[16] == 16);
  CHECK(map[79] == 79);
}

TEST_CASE("a zero SSD encoding decodes to its anchor") {
  const float zero[4] = {0, 0, 0, 0};
  const Box b = decode_ssd_box(zero, {0.5f, 0.25f, 0.2f, 0.4f});
  CHECK(b.x1 == Approx(0.05));
  CHECK(b.x2 == Approx(0.45));
  CHECK(b.y1 == Approx(0.4));
  CHECK(b.y2 == Approx(0.6));
}

TEST_CASE("SSD encodings shift the centre by t/10 anchor sizes and scale the size by exp(t/5)") {
  const float e[4] = {1.0f, -2.0f, 5.0f, 0.0f};  // ty, tx, th, tw
  const Box b = decode_ssd_box(e, {0.5f, 0.5f, 0.2f, 0.4f});
  CHECK(b.center_y() == Approx(0.5 + 0.1 * 0.2));
  CHECK(b.center_x() == Approx(0.5 - 0.2 * 0.4));
  CHECK(b.height() == Approx(std::exp(1.0) * 0.2));
  CHECK(b.width() == Approx(0.4));
}

TEST_CASE("decode_ssd keeps each anchor's best non-background class above the threshold") {
  const std::vector<Anchor> anchors = {{0.5f, 0.5f, 0.2f, 0.2f}, {0.2f, 0.2f, 0.1f, 0.1f}};
  const float enc[8] = {};
  const float scores[8] = {0.9f, 0.1f, 0.3f, 0.2f,   // background wins, but classes < 0.4
                           0.1f, 0.2f, 0.7f, 0.5f};  // label 1 (column 2)
  const auto c = decode_ssd(enc, scores, anchors, 4, 0.4f);
  REQUIRE(c.size() == 1u);
  CHECK(c[0].label == 1);
  CHECK(c[0].confidence == Approx(0.7));
  CHECK(c[0].box.center_x() == Approx(0.2));
}

TEST_CASE("decode_yolo_rows reads centre, size and the best class score") {
  const float rows[2 * 8] = {0.5f, 0.25f, 0.2f, 0.1f, 0.9f, 0.1f, 0.8f, 0.3f,
                             0.5f, 0.5f,  0.5f, 0.5f, 0.2f, 0.1f, 0.1f, 0.1f};
  const auto c = decode_yolo_rows(rows, 2, 8, 0.5f);
  REQUIRE(c.size() == 1u);
  CHECK(c[0].label == 1);
  CHECK(c[0].confidence == Approx(0.8));
  CHECK(c[0].box.x1 == Approx(0.4));
  CHECK(c[0].box.y2 == Approx(0.3));
}

TEST_CASE("IoU of two unit-offset squares is 1/7") {
  CHECK(iou({0, 0, 2, 2}, {1, 1, 3, 3}) == Approx(1.0 / 7));
  CHECK(iou({0, 0, 1, 1}, {2, 2, 3, 3}) == 0.0f);
}

TEST_CASE("NMS drops a weaker overlapping box of the same class only") {
  std::vector<Detection> d = {{2, "car", {0, 0, 10, 10}, 0.6f},
                              {2, "car", {1, 0, 11, 10}, 0.9f},  // IoU 9/11 with the first
                              {7, "truck", {0, 0, 10, 10}, 0.5f},
                              {2, "car", {20, 0, 30, 10}, 0.4f}};
  const auto kept = class_aware_nms(d, 0.5f, 10);
  REQUIRE(kept.size() == 3u);
  CHECK(kept[0].confidence == 0.9f);
  CHECK(kept[1].class_name == "truck");
  CHECK(kept[2].box.x1 == 20.0f);
  CHECK(class_aware_nms(d, 0.5f, 1).size() == 1u);
}

TEST_CASE("finish maps labels to COCO, drops ignored classes and scales boxes to the frame") {
  const std::vector<int> labels = {0, -1, 16};  // person, not COCO, dog
  const std::vector<Candidate> c = {
      {0, 0.9f, {0.1f, 0.2f, 0.5f, 1.2f}}, {1, 0.9f, {0.1f, 0.1f, 0.2f, 0.2f}}, {2, 0.8f, {0.5f, 0.5f, 0.6f, 0.6f}}};
  const auto d = finish(c, {&labels, {"dog"}, 200, 100, 0.5f, 10});
  REQUIRE(d.size() == 1u);
  CHECK(d[0].class_id == 0);
  CHECK(d[0].class_name == "person");
  CHECK(d[0].box == Box{20, 20, 100, 100});  // clipped at the bottom edge
}

TEST_CASE("labels files with 'id name' lines keep their ids, plain lines count") {
  const auto tflite = parse_label_map("0  person\n2  car\n17  dog\n");
  REQUIRE(tflite.size() == 18u);
  CHECK(tflite[0] == 0);
  CHECK(tflite[1] == -1);
  CHECK(tflite[2] == 2);
  CHECK(tflite[17] == 16);
  const auto darknet = parse_label_map("person\nmotorbike\n\ntvmonitor\nunicorn\n");
  CHECK(darknet == std::vector<int>{0, 3, 62, -1});
}

TEST_CASE("the TFLite and Darknet COCO labels files both name all 80 classes") {
  for (const std::string& path :
       {std::string(SEMVTR_SOURCE_DIR "/models/coco_labels.txt"), std::string("/usr/share/darknet/data/coco.names")}) {
    if (!std::filesystem::exists(path)) {
      WARN("skipped: " << path << " is absent");
      continue;
    }
    const auto map = load_label_map(path);
    INFO(path);
    CHECK(std::count_if(map.begin(), map.end(), [](int id) { return id >= 0; }) == 80);
  }
}
