// semvtr world render end to end: the frame it writes is the simulator's camera picture at the
// pose, and the real SSD reads photo-arena's pictures in it where the objects stand.

#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "semvtr/drone/simulator.hpp"

using nlohmann::json;
using namespace semvtr;

namespace {

const std::string kArena = SEMVTR_SHARED_DIR "/worlds/photo-arena.json";
const std::string kModels = SEMVTR_SOURCE_DIR "/models/";
const std::string kFrame = (std::filesystem::temp_directory_path() / "semvtr-world-render-test.png").string();

// Runs the semvtr binary; its standard output, and the exit status in `status`.
std::string run_semvtr(const std::string& args, int& status) {
  FILE* pipe = popen((std::string(SEMVTR_BINARY) + " " + args).c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string out;
  char buf[4096];
  while (const std::size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  status = pclose(pipe);
  return out;
}

void render_at(const std::string& at) {
  if (!std::filesystem::is_directory("/usr/share/tuxpaint/stamps"))
    FAIL("photo-arena's pictures are missing: install the Debian package tuxpaint-stamps-default");
  int status = -1;
  run_semvtr("world render --world " + kArena + " --at " + at + " --out " + kFrame, status);
  REQUIRE(status == 0);
}

Box true_box(const std::string& id, const Pose& at) {
  Simulator sim(load_world(kArena), 1);
  sim.reset(at, FlyingState::hovering);
  for (const auto& o : sim.world().objects)
    if (o.id == id) return sim.view_of(o).box;
  FAIL("no object " << id);
  return {};
}

double overlap(const Box& a, const Box& b) {  // intersection over union
  const double i = intersection_area(a, b);
  return i / (a.area() + b.area() - i);
}

}  // namespace

TEST_CASE("world render writes the simulator's camera picture at the pose", "[world-render]") {
  render_at("2.5,3.0,1.5,90");
  Simulator sim(load_world(kArena), 1);
  sim.reset({2.5, 3.0, 1.5, std::numbers::pi / 2}, FlyingState::hovering);
  const cv::Mat written = cv::imread(kFrame);
  REQUIRE(written.size() == cv::Size(856, 480));
  CHECK(cv::norm(written, sim.render(), cv::NORM_INF) == 0);
}

TEST_CASE("SSD reads the stop sign and the clock where photo-arena puts them", "[world-render]") {
  render_at("2.5,3.0,1.5,90");
  int status = -1;
  const json out = json::parse(run_semvtr("detect " + kFrame + " --json --threshold 0.5 --model " + kModels +
                                              "ssd_mobilenet_v2_coco.onnx --labels " + kModels + "coco_labels.txt",
                                          status));
  REQUIRE(status == 0);
  const Pose at{2.5, 3.0, 1.5, std::numbers::pi / 2};
  for (const auto& [id, label] : {std::pair{"stop-n", "stop sign"}, std::pair{"clock-n", "clock"}}) {
    INFO(id << " as " << label << " in " << out.dump());
    const Box expected = true_box(id, at);
    double best = 0;
    for (const auto& d : out["detections"])
      if (d["class"] == label) {
        const auto& b = d["box"];
        best = std::max(
            best, overlap(expected, Box{b[0].get<float>(), b[1].get<float>(), b[2].get<float>(), b[3].get<float>()}));
      }
    CHECK(best > 0.4);  // the object's box is its whole size, the picture may be narrower
  }
}
