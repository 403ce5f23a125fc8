// The real SSD MobileNet V2 COCO model on Darknet's photos: what a person sees in them, where,
// and the same under lighting changes, shifts and scaling. Boxes were measured by hand.

#include <filesystem>
#include <optional>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "detail/decode.hpp"
#include "semvtr/detector/detector.hpp"

using namespace semvtr;

namespace {

const std::string kModel = SEMVTR_SOURCE_DIR "/models/ssd_mobilenet_v2_coco.onnx";
const std::string kPhotos = "/usr/share/darknet/data/";

struct Seen {
  std::vector<std::string> classes;  // any one of them
  Box box;                           // measured by hand, pixels
};

struct Photo {
  std::string file;
  std::vector<Seen> objects;
};

const std::vector<Photo> kPhotosSeen = {
    {"dog.jpg", {{{"dog"}, {130, 220, 310, 540}},
                 {{"bicycle"}, {125, 135, 565, 420}},
                 {{"car", "truck"}, {465, 75, 690, 170}}}},
    {"person.jpg", {{{"person"}, {190, 100, 275, 375}}, {{"horse"}, {405, 138, 600, 345}}}},
    {"giraffe.jpg", {{{"giraffe"}, {168, 30, 448, 440}}, {{"zebra"}, {248, 205, 425, 430}}}},
};

// One detector for the whole program: loading the 24 MB graph takes a while.
Detector* ssd() {
  static std::unique_ptr<Detector> detector = [] {
    if (!std::filesystem::exists(kModel)) return std::unique_ptr<Detector>();
    DetectorConfig c;
    c.model_path = kModel;
    c.labels_path = SEMVTR_SOURCE_DIR "/models/coco_labels.txt";
    return make_detector(c);
  }();
  if (!detector) WARN("skipped: " << kModel << " is absent; run `bash scripts/setup-models.sh`");
  return detector.get();
}

cv::Mat photo(const std::string& file) {
  cv::Mat m = cv::imread(kPhotos + file);
  REQUIRE_FALSE(m.empty());
  return m;
}

// The detection of one of `classes` overlapping `where` most, if any.
std::optional<Detection> best_match(const std::vector<Detection>& dets,
                                    const std::vector<std::string>& classes, const Box& where) {
  std::optional<Detection> best;
  for (const auto& d : dets) {
    if (std::find(classes.begin(), classes.end(), d.class_name) == classes.end()) continue;
    if (!best || detail::iou(d.box, where) > detail::iou(best->box, where)) best = d;
  }
  return best;
}

// Every object of `p` is found with IoU >= min_iou against its box under `move`.
template <class Move>
void check_photo(const Photo& p, const cv::Mat& image, Move move, float min_iou) {
  const auto dets = ssd()->detect(image);
  for (const auto& seen : p.objects) {
    const Box expected = move(seen.box);
    INFO(p.file << ": " << seen.classes.front() << " expected at " << expected.x1 << ","
                << expected.y1 << " - " << expected.x2 << "," << expected.y2);
    const auto found = best_match(dets, seen.classes, expected);
    REQUIRE(found.has_value());
    INFO("found at " << found->box.x1 << "," << found->box.y1 << " - " << found->box.x2 << ","
                     << found->box.y2 << " confidence " << found->confidence);
    CHECK(detail::iou(found->box, expected) >= min_iou);
    CHECK(found->confidence >= 0.5f);
  }
}

const auto kSame = [](const Box& b) { return b; };
constexpr float kHandIou = 0.7f;  // hand-measured boxes are loose by a few pixels

}  // namespace

TEST_CASE("dog.jpg: a dog, a bicycle and a car or truck, where they are") {
  if (!ssd()) return;
  check_photo(kPhotosSeen[0], photo("dog.jpg"), kSame, kHandIou);
}

TEST_CASE("person.jpg: a person and a horse, where they are") {
  if (!ssd()) return;
  check_photo(kPhotosSeen[1], photo("person.jpg"), kSame, kHandIou);
}

TEST_CASE("giraffe.jpg: a giraffe and a zebra, where they are") {
  if (!ssd()) return;
  check_photo(kPhotosSeen[2], photo("giraffe.jpg"), kSame, kHandIou);
}

TEST_CASE("a darker or brighter photo gives the same objects in the same places") {
  if (!ssd()) return;
  for (const auto& p : kPhotosSeen) {
    for (const auto& [gain, offset] : {std::pair{0.5, 0.0}, std::pair{1.0, 50.0}}) {
      cv::Mat changed;
      photo(p.file).convertTo(changed, -1, gain, offset);
      INFO("gain " << gain << " offset " << offset);
      check_photo(p, changed, kSame, kHandIou);
    }
  }
}

TEST_CASE("a shifted photo gives the same objects, moved by the shift") {
  if (!ssd()) return;
  for (const auto& p : kPhotosSeen) {
    for (const auto& [dx, dy] : {std::pair{80, 0}, std::pair{0, 60}, std::pair{60, 40}}) {
      const cv::Mat original = photo(p.file);
      // A larger grey canvas with the photo at (dx, dy): nothing of the photo is lost.
      cv::Mat shifted(original.rows + dy, original.cols + dx, CV_8UC3, cv::Scalar::all(128));
      original.copyTo(shifted(cv::Rect(dx, dy, original.cols, original.rows)));
      const auto move = [dx = float(dx), dy = float(dy)](const Box& b) {
        return Box{b.x1 + dx, b.y1 + dy, b.x2 + dx, b.y2 + dy};
      };
      INFO("shift " << dx << "," << dy);
      check_photo(p, shifted, move, kHandIou);
    }
  }
}

TEST_CASE("a scaled photo gives the same objects, scaled by the same factor") {
  if (!ssd()) return;
  for (const auto& p : kPhotosSeen) {
    for (const double s : {0.5, 1.5}) {
      cv::Mat scaled;
      cv::resize(photo(p.file), scaled, cv::Size(), s, s, cv::INTER_AREA);
      const auto move = [s = float(s)](const Box& b) {
        return Box{b.x1 * s, b.y1 * s, b.x2 * s, b.y2 * s};
      };
      INFO("scale " << s);
      check_photo(p, scaled, move, kHandIou);
    }
  }
}
