// The real models (SSD MobileNet V2 COCO, NanoDet COCO) on Darknet's photos: what a person
// sees in them, where, and the same under lighting changes, shifts and scaling. Boxes were
// measured by hand. Every test runs once per model, in a section named after it.

#include <filesystem>
#include <map>
#include <optional>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "detail/decode.hpp"
#include "semvtr/detector/detector.hpp"

using namespace semvtr;

namespace {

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
    {"dog.jpg",
     {{{"dog"}, {130, 220, 310, 540}}, {{"bicycle"}, {125, 135, 565, 420}}, {{"car", "truck"}, {465, 75, 690, 170}}}},
    {"person.jpg", {{{"person"}, {190, 100, 275, 375}}, {{"horse"}, {405, 138, 600, 345}}}},
    {"giraffe.jpg", {{{"giraffe"}, {168, 30, 448, 440}}, {{"zebra"}, {248, 205, 425, 430}}}},
};

struct Model {
  const char* name;
  DetectorKind kind;
  float min_confidence;              // NanoDet's IoU-aware scores run lower than the SSD's
  float min_iou;                     // against the hand-measured boxes, which are loose by a few pixels
  const char* model_path = nullptr;  // the kind's default when null
};

// NanoDet's zebra box leaves out the rump behind the giraffe's leg: IoU 0.59..0.63 with the
// hand-measured box over the copies below (its other boxes reach 0.7).
const Model kModels[] = {{"SSD MobileNet V2", DetectorKind::ssd_onnx, 0.5f, 0.7f},
                         {"SSD MobileNet V2 float graph", DetectorKind::ssd_onnx, 0.5f, 0.7f, kSsdFloatModel},
                         {"NanoDet", DetectorKind::nanodet_onnx, 0.3f, 0.55f}};

// One detector per model for the whole program: loading a graph takes a while. Null (with a
// WARN) when setup-models.sh has not run.
Detector* detector(const Model& m) {
  static std::map<std::string, std::unique_ptr<Detector>> loaded;
  auto& d = loaded[m.name];
  DetectorConfig c = detector_defaults(m.kind);
  if (m.model_path) c.model_path = m.model_path;
  c.model_path = SEMVTR_SOURCE_DIR "/" + c.model_path;
  if (!c.labels_path.empty()) c.labels_path = SEMVTR_SOURCE_DIR "/" + c.labels_path;
  if (!d && std::filesystem::exists(c.model_path)) d = make_detector(c);
  if (!d) WARN("skipped: " << c.model_path << " is absent; run `bash scripts/setup-models.sh`");
  return d.get();
}

// Runs `test(model, detector)` in a section per model whose file is there.
template <class Test> void for_each_model(Test test) {
  for (const Model& m : kModels) DYNAMIC_SECTION(m.name) {
      if (Detector* d = detector(m)) test(m, *d);
    }
}

cv::Mat photo(const std::string& file) {
  cv::Mat m = cv::imread(kPhotos + file);
  REQUIRE_FALSE(m.empty());
  return m;
}

// The detection of one of `classes` overlapping `where` most, if any.
std::optional<Detection> best_match(const std::vector<Detection>& dets, const std::vector<std::string>& classes,
                                    const Box& where) {
  std::optional<Detection> best;
  for (const auto& d : dets) {
    if (std::find(classes.begin(), classes.end(), d.class_name) == classes.end()) continue;
    if (!best || detail::iou(d.box, where) > detail::iou(best->box, where)) best = d;
  }
  return best;
}

// Every object of `p` is found with IoU >= m.min_iou against its box under `move`.
template <class Move>
void check_photo(const Model& m, Detector& detector, const Photo& p, const cv::Mat& image, Move move) {
  const auto dets = detector.detect(image);
  for (const auto& seen : p.objects) {
    const Box expected = move(seen.box);
    INFO(p.file << ": " << seen.classes.front() << " expected at " << expected.x1 << "," << expected.y1 << " - "
                << expected.x2 << "," << expected.y2);
    const auto found = best_match(dets, seen.classes, expected);
    REQUIRE(found.has_value());
    INFO("found at " << found->box.x1 << "," << found->box.y1 << " - " << found->box.x2 << "," << found->box.y2
                     << " confidence " << found->confidence);
    CHECK(detail::iou(found->box, expected) >= m.min_iou);
    CHECK(found->confidence >= m.min_confidence);
  }
}

const auto kSame = [](const Box& b) { return b; };

}  // namespace

TEST_CASE("dog.jpg: a dog, a bicycle and a car or truck, where they are") {
  for_each_model([](const Model& m, Detector& d) { check_photo(m, d, kPhotosSeen[0], photo("dog.jpg"), kSame); });
}

TEST_CASE("person.jpg: a person and a horse, where they are") {
  for_each_model([](const Model& m, Detector& d) { check_photo(m, d, kPhotosSeen[1], photo("person.jpg"), kSame); });
}

TEST_CASE("giraffe.jpg: a giraffe and a zebra, where they are") {
  for_each_model([](const Model& m, Detector& d) { check_photo(m, d, kPhotosSeen[2], photo("giraffe.jpg"), kSame); });
}

TEST_CASE("a darker or brighter photo gives the same objects in the same places") {
  for_each_model([](const Model& m, Detector& d) {
    for (const auto& p : kPhotosSeen) {
      for (const auto& [gain, offset] : {std::pair{0.5, 0.0}, std::pair{1.0, 50.0}}) {
        cv::Mat changed;
        photo(p.file).convertTo(changed, -1, gain, offset);
        INFO("gain " << gain << " offset " << offset);
        check_photo(m, d, p, changed, kSame);
      }
    }
  });
}

TEST_CASE("a shifted photo gives the same objects, moved by the shift") {
  for_each_model([](const Model& m, Detector& d) {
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
        check_photo(m, d, p, shifted, move);
      }
    }
  });
}

TEST_CASE("a scaled photo gives the same objects, scaled by the same factor") {
  for_each_model([](const Model& m, Detector& d) {
    for (const auto& p : kPhotosSeen) {
      for (const double s : {0.5, 1.5}) {
        cv::Mat scaled;
        cv::resize(photo(p.file), scaled, cv::Size(), s, s, cv::INTER_AREA);
        const auto move = [s = float(s)](const Box& b) { return Box{b.x1 * s, b.y1 * s, b.x2 * s, b.y2 * s}; };
        INFO("scale " << s);
        check_photo(m, d, p, scaled, move);
      }
    }
  });
}

// A photo scaled down into the middle of a camera-sized frame, as a far object looks.
cv::Mat far_in_frame(const cv::Mat& photo, double scale, cv::Point& at) {
  cv::Mat frame(480, 856, CV_8UC3, cv::Scalar::all(128));
  cv::Mat small;
  cv::resize(photo, small, cv::Size(), scale, scale, cv::INTER_AREA);
  at = {(frame.cols - small.cols) / 2, (frame.rows - small.rows) / 2};
  small.copyTo(frame(cv::Rect(at, small.size())));
  return frame;
}

// The default model's configuration with its files in the source tree; empty (with a WARN) when
// setup-models.sh has not run.
std::optional<DetectorConfig> default_model_config() {
  DetectorConfig c;
  c.model_path = SEMVTR_SOURCE_DIR "/" + c.model_path;
  c.labels_path = SEMVTR_SOURCE_DIR "/" + c.labels_path;
  if (std::filesystem::exists(c.model_path)) return c;
  WARN("skipped: " << c.model_path << " is absent; run `bash scripts/setup-models.sh`");
  return std::nullopt;
}

TEST_CASE("the far-field tile finds a far object the whole frame at 300x300 misses") {
  const auto source = default_model_config();
  if (!source) return;
  DetectorConfig c = *source;
  const auto whole = make_detector(c);
  c.tile_px = 300;
  c.tile_center_y = 0.5f;  // on the giraffe, which sits in the frame's middle
  const auto tiled = make_detector(c);
  const Photo& p = kPhotosSeen[2];  // giraffe.jpg
  const double s = 0.28;            // the giraffe about 80x115 px of the frame, 28x40 of the network's input
  cv::Point at;
  const cv::Mat frame = far_in_frame(photo(p.file), s, at);
  const auto move = [&](const Box& b) {
    return Box{float(b.x1 * s + at.x), float(b.y1 * s + at.y), float(b.x2 * s + at.x), float(b.y2 * s + at.y)};
  };
  const Seen& giraffe = p.objects[0];
  CHECK_FALSE(best_match(whole->detect(frame), giraffe.classes, move(giraffe.box)).has_value());
  const auto found = best_match(tiled->detect(frame), giraffe.classes, move(giraffe.box));
  REQUIRE(found.has_value());
  CHECK(detail::iou(found->box, move(giraffe.box)) >= 0.6f);
}

// The photo under photo-arena-dim's light (render.lighting): exposure 0.45, a warm tint
// [1.1, 0.95, 0.75] (R, G, B) and Gaussian sensor noise of 6 levels, drawn from a fixed seed.
cv::Mat in_dim_light(const cv::Mat& photo) {
  cv::Mat f;
  photo.convertTo(f, CV_32FC3);
  f = f.mul(cv::Scalar(0.45 * 0.75, 0.45 * 0.95, 0.45 * 1.1));
  cv::Mat noise(photo.size(), CV_32FC3);
  cv::theRNG().state = 7;
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(6));
  cv::Mat out;
  cv::Mat(f + noise).convertTo(out, CV_8UC3);
  return out;
}

// The corrections that read photo-arena-dim (docs/detector.md, "Before the network").
DetectorConfig corrected(DetectorConfig c) {
  c.white_balance = WhiteBalance::gray_world;
  c.target_mean = 110;
  c.denoise = Denoise::bilateral;
  c.denoise_px = 2;
  c.denoise_level = 40;
  c.denoise_min_noise = 5;
  return c;
}

int count_of(const std::vector<Detection>& dets, const std::string& name, float min_confidence) {
  return static_cast<int>(std::count_if(dets.begin(), dets.end(), [&](const Detection& d) {
    return d.class_name == name && d.confidence >= min_confidence;
  }));
}

TEST_CASE("in a dim, warm, noisy light the corrections give back what the photo shows") {
  const auto source = default_model_config();
  if (!source) return;
  const DetectorConfig& c = *source;
  const auto as_is = make_detector(c);
  const auto with_corrections = make_detector(corrected(c));
  SECTION("dog.jpg: the car behind the bicycle") {
    const Seen& car = kPhotosSeen[0].objects[2];
    const cv::Mat dim = in_dim_light(photo("dog.jpg"));
    CHECK_FALSE(best_match(as_is->detect(dim), car.classes, car.box).has_value());
    const auto found = best_match(with_corrections->detect(dim), car.classes, car.box);
    REQUIRE(found.has_value());
    CHECK(detail::iou(found->box, car.box) >= 0.7f);
  }
  SECTION("kite.jpg: the kites in the sky") {
    const cv::Mat bright = photo("kite.jpg");
    const cv::Mat dim = in_dim_light(bright);
    CHECK(count_of(as_is->detect(bright), "kite", 0.5f) == 4);
    CHECK(count_of(as_is->detect(dim), "kite", 0.5f) == 1);
    CHECK(count_of(with_corrections->detect(dim), "kite", 0.5f) == 3);
  }
}
