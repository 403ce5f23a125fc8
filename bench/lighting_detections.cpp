// What another light costs the detector: at poses along a world's teach path, the detector on
// that world's render (the teach) and on another world's render at the same poses (the repeat,
// e.g. photo-arena and photo-arena-dim), for each detector configuration given, and how many of
// the teach's detections the repeat keeps (same class, IoU >= 0.5). Not a timing: a table of
// counts, with each configuration's mean preprocessing time.
//
// usage: lighting_detections TEACH REPEAT [--poses N] [--verbose] [--dump DIR] [DETECTOR.json ...]
//   (run in the source tree, where models/ is; no DETECTOR.json: the SSD's defaults with
//   `--tile 300 --tiles 2`; each file holds a "detector" configuration, docs/detector.md)

#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>

#include <nlohmann/json.hpp>

#include <opencv2/imgcodecs.hpp>

#include "detail/decode.hpp"
#include "detail/preprocess.hpp"
#include "kept_detections.hpp"
#include "semvtr/detector/detector.hpp"
#include "semvtr/drone/simulator.hpp"
#include "semvtr/drone/teach_path.hpp"
#include "semvtr/drone/world.hpp"

using namespace semvtr;

namespace {

using bench::kept;

std::string classes(const std::vector<Detection>& dets) {
  std::string s;
  char confidence[8];
  for (const auto& d : dets) {
    std::snprintf(confidence, sizeof confidence, " %.2f", d.confidence);
    s += (s.empty() ? "" : ",") + d.class_name + confidence;
  }
  return s;
}

// The picture of `world` at `pose`; a simulator per pose, so that each frame draws its own noise.
cv::Mat render(const World& world, const Pose& pose, std::uint64_t seed) {
  Simulator sim(world, seed);
  sim.reset(pose);
  return sim.render();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  int poses = 40;
  bool verbose = false;
  std::string dump;  // a folder for the frames, as rendered and as each configuration corrects them
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--poses" && i + 1 < argc)
      poses = std::stoi(argv[++i]);
    else if (a == "--verbose")
      verbose = true;
    else if (a == "--dump" && i + 1 < argc)
      dump = argv[++i];
    else
      files.push_back(a);
  }
  if (argc < 3 || poses < 2) {
    std::cerr << "usage: lighting_detections TEACH REPEAT [--poses N] [--verbose] [--dump DIR] [DETECTOR.json ...]\n";
    return 2;
  }
  const World teach_world = world_named(argv[1]);
  const World repeat_world = world_named(argv[2]);
  TeachAutopilot teach(teach_world);
  std::vector<double> at;
  std::vector<cv::Mat> teach_frames, repeat_frames;
  for (int i = 0; i < poses; ++i) {
    at.push_back(teach.path().length_m() * i / (poses - 1));
    const Pose pose = teach.path().pose_at(at.back());
    teach_frames.push_back(render(teach_world, pose, 1 + i));
    repeat_frames.push_back(render(repeat_world, pose, 1 + i));
  }
  std::vector<DetectorConfig> configs;
  if (files.empty()) {
    DetectorConfig c;
    c.tile_px = 300;
    c.tile_count = 2;
    configs.push_back(c);
    files.push_back("(ssd --tile 300 --tiles 2)");
  }
  for (std::size_t f = configs.size(); f < files.size(); ++f) {
    std::ifstream in(files[f]);
    if (!in) throw std::invalid_argument("cannot read '" + files[f] + "'");
    configs.push_back(detector_config_from_json(nlohmann::json::parse(in)));
  }
  std::printf("%s -> %s, %d poses along %.1f m\n", teach_world.name.c_str(), repeat_world.name.c_str(), poses,
              teach.path().length_m());
  for (std::size_t f = 0; f < configs.size(); ++f) {
    auto detector = make_detector(configs[f]);
    int teach_total = 0, repeat_total = 0, kept_total = 0;
    double preprocess_ms = 0;
    std::map<std::string, std::pair<int, int>> per_class;  // teach, repeat
    const auto by_class = [&](const std::vector<Detection>& dets, bool repeat) {
      for (const auto& d : dets) ++(repeat ? per_class[d.class_name].second : per_class[d.class_name].first);
    };
    std::printf("\n%s: %s\n", files[f].c_str(), to_json(configs[f]).dump().c_str());
    if (verbose) std::printf("   s_m teach repeat kept  teach classes | repeat classes\n");
    for (int i = 0; i < poses; ++i) {
      if (!dump.empty()) {
        const std::string name = dump + "/" + std::to_string(i);
        cv::imwrite(name + "-teach.png", teach_frames[i]);
        cv::imwrite(name + "-repeat.png", repeat_frames[i]);
        cv::imwrite(name + "-teach-" + std::to_string(f) + ".png", detail::preprocess(teach_frames[i], configs[f]));
        cv::imwrite(name + "-repeat-" + std::to_string(f) + ".png", detail::preprocess(repeat_frames[i], configs[f]));
      }
      const auto on_teach = detector->detect(teach_frames[i]);
      preprocess_ms += detector->last_stage_times().preprocess_ms;
      const auto on_repeat = detector->detect(repeat_frames[i]);
      preprocess_ms += detector->last_stage_times().preprocess_ms;
      const int k = kept(on_teach, on_repeat);
      if (verbose)
        std::printf("%6.2f %5zu %6zu %4d  %s | %s\n", at[i], on_teach.size(), on_repeat.size(), k,
                    classes(on_teach).c_str(), classes(on_repeat).c_str());
      teach_total += static_cast<int>(on_teach.size());
      repeat_total += static_cast<int>(on_repeat.size());
      kept_total += k;
      by_class(on_teach, false);
      by_class(on_repeat, true);
    }
    std::printf(
        "teach %d detections (%.2f a frame), repeat %d (%.2f), kept %d (%.0f %% of the teach's); "
        "preprocess %.2f ms a frame\n  per class teach/repeat:",
        teach_total, double(teach_total) / poses, repeat_total, double(repeat_total) / poses, kept_total,
        teach_total ? 100.0 * kept_total / teach_total : 0.0, preprocess_ms / (2 * poses));
    for (const auto& [name, n] : per_class) std::printf(" %s %d/%d", name.c_str(), n.first, n.second);
    std::printf("\n");
  }
  return 0;
}
