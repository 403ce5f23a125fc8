// semvtr route teach-frames / localize end to end, through the real SSD: a camera panning
// across dog.jpg (the bicycle and the car are the landmarks) taught from an image folder and
// relocalized from a video of the same pan at twice the speed.

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "semvtr/storage/data_dir_lock.hpp"
#include "semvtr/storage/route_store.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kModels = SEMVTR_SOURCE_DIR "/models/";
constexpr int kFrames = 30, kStep = 8;  // 30 crops 8 px apart

const std::string kSsdArgs =
    " --model " + kModels + "ssd_mobilenet_v2_coco.onnx --labels " + kModels + "coco_labels.txt";

// Runs the semvtr binary with the detector `model` (its options); returns its standard output
// as lines and sets `status`.
std::vector<std::string> run_semvtr(const std::string& args, int& status, const std::string& model = kSsdArgs) {
  const std::string cmd = std::string(SEMVTR_BINARY) + " " + args + model;
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::vector<std::string> lines;
  char buf[4096];
  std::string line;
  while (fgets(buf, sizeof buf, pipe)) {
    line += buf;
    if (!line.empty() && line.back() == '\n') {
      line.pop_back();
      lines.push_back(line);
      line.clear();
    }
  }
  status = pclose(pipe);
  return lines;
}

// Every entry of a folder, hidden ones too (staging folders), sorted.
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

cv::Mat pan_frame(const cv::Mat& photo, int i) { return photo(cv::Rect(i * kStep, 40, 520, 400)).clone(); }

struct PanFixture {
  fs::path dir;
  explicit PanFixture(const std::string& name) : dir(fs::temp_directory_path() / ("semvtr-route-frames-" + name)) {
    fs::remove_all(dir);
    fs::create_directories(dir / "frames");
    const cv::Mat photo = cv::imread("/usr/share/darknet/data/dog.jpg");
    REQUIRE_FALSE(photo.empty());
    cv::VideoWriter video((dir / "pan.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                          cv::Size(520, 400));
    REQUIRE(video.isOpened());
    for (int i = 0; i < kFrames; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "%03d.jpg", i);
      cv::imwrite((dir / "frames" / name).string(), pan_frame(photo, i));
      video.write(pan_frame(photo, i));
    }
  }
  ~PanFixture() { fs::remove_all(dir); }
};

}  // namespace

TEST_CASE("a route taught from a folder pan relocalizes a video of the pan frame by frame") {
  if (!fs::exists(kModels + "ssd_mobilenet_v2_coco.onnx")) {
    WARN("skipped: the SSD model is absent; run `bash scripts/setup-models.sh`");
    return;
  }
  PanFixture pan("relocalize");
  const std::string data = " --data " + (pan.dir / "data").string();
  int status = -1;
  const auto taught =
      run_semvtr("route teach-frames --name 'Porch pan' --frames " + (pan.dir / "frames").string() + data, status);
  REQUIRE(status == 0);
  REQUIRE(taught.size() == 1u);
  const json summary = json::parse(taught[0]);
  CHECK(summary["route"] == "porch-pan");
  CHECK(summary["keyframes"] == kFrames);

  const auto lines =
      run_semvtr("route localize --route porch-pan --every 2 --video " + (pan.dir / "pan.avi").string() + data, status);
  REQUIRE(status == 0);
  REQUIRE(lines.size() == std::size_t(kFrames / 2));
  int localized = 0;
  for (const auto& l : lines) {
    const json m = json::parse(l);
    INFO(l);
    if (!m["localized"].get<bool>()) continue;
    ++localized;
    // Neighbouring keyframes differ by an 8 px shift only: two of them is the matcher's
    // resolution here, against the 30 keyframes of the route.
    CHECK(std::abs(m["keyframe"].get<int>() - m["frame"].get<int>()) <= 2);
  }
  CHECK(json::parse(lines.back())["localized"] == true);
  CHECK(localized >= 3);
}

TEST_CASE("localize names a route that does not exist") {
  if (!fs::exists(kModels + "ssd_mobilenet_v2_coco.onnx")) return;
  PanFixture pan("missing");
  int status = 0;
  run_semvtr("route localize --route nowhere --frames " + (pan.dir / "frames").string() + " --data " +
                 (pan.dir / "data").string() + " 2>&1",
             status);
  CHECK(status != 0);
}

TEST_CASE("route teach-frames is refused while another process holds DATA, and localize reads it anyway") {
  if (!fs::exists(kModels + "ssd_mobilenet_v2_coco.onnx")) return;
  PanFixture pan("locked");
  const fs::path data = pan.dir / "data";
  const std::string frames = " --every 10 --frames " + (pan.dir / "frames").string() + " --data " + data.string();
  int status = -1;
  const auto taught = run_semvtr("route teach-frames --name 'Porch pan'" + frames, status);
  REQUIRE(status == 0);  // nobody holds DATA: taught
  REQUIRE(taught.size() == 1u);
  CHECK(json::parse(taught[0])["keyframes"] == kFrames / 10);
  const std::vector<std::string> before = entries(data / "routes");
  REQUIRE(before == std::vector<std::string>{"porch-pan"});

  const semvtr::DataDirLock server(data);  // as `semvtr serve` holds it
  const auto refused = run_semvtr("route teach-frames --name 'Second pan'" + frames + " 2>&1", status);
  CHECK(status != 0);
  std::string output;
  for (const auto& l : refused) output += l + "\n";
  INFO(output);
  CHECK(output.find("in use by another semvtr process (pid " + std::to_string(::getpid()) + ")") != std::string::npos);
  CHECK(output.find("REST API") != std::string::npos);
  CHECK(entries(data / "routes") == before);  // no route, no staging folder

  const auto lines = run_semvtr("route localize --route porch-pan" + frames, status);
  CHECK(status == 0);
  CHECK(lines.size() == std::size_t(kFrames / 10));
}

TEST_CASE("a route taught through NanoDet keeps its landmarks from NanoDet's own threshold") {
  const std::string nanodet = kModels + "nanodet.onnx";
  if (!fs::exists(nanodet) || !fs::exists(kModels + "ssd_mobilenet_v2_coco.onnx")) {
    WARN("skipped: a model is absent; run `bash scripts/setup-models.sh`");
    return;
  }
  PanFixture pan("landmarks");
  const std::string frames =
      " --every 10 --frames " + (pan.dir / "frames").string() + " --data " + (pan.dir / "data").string();
  int status = -1;
  run_semvtr("route teach-frames --name nano" + frames, status, " --model nanodet --model " + nanodet);
  REQUIRE(status == 0);
  run_semvtr("route teach-frames --name ssd" + frames, status);
  REQUIRE(status == 0);
  const semvtr::RouteStore store(pan.dir / "data");
  // The filter floor recorded with each route: NanoDet's threshold 0.3, the SSD's 0.55.
  CHECK(store.load("nano").manifest.config["filter"]["min_confidence"].get<double>() == Approx(0.3).margin(1e-6));
  CHECK(store.load("ssd").manifest.config["filter"]["min_confidence"].get<double>() == Approx(0.55).margin(1e-6));
}
