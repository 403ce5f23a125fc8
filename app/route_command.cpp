// semvtr route teach-frames / localize: teaching from and localizing in recorded video or an
// image folder, offline, through the real detector.

#include <fstream>
#include <iostream>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "frame_source.hpp"
#include "options.hpp"
#include "semvtr/core/config.hpp"
#include "semvtr/core/route_audit.hpp"
#include "semvtr/core/sequence_matcher.hpp"
#include "semvtr/core/similarity.hpp"
#include "semvtr/detector/mission_filter.hpp"
#include "semvtr/storage/data_dir_lock.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr::app {
namespace {

constexpr const char* kRouteHelp =
    "usage: semvtr route teach-frames --name NAME (--video FILE | --frames DIR) [options]\n"
    "       semvtr route localize --route ID (--video FILE | --frames DIR) [options]\n"
    "       semvtr route audit ID [--data DIR] [--profile NAME] [--config FILE] [--audit-config FILE] [--json]\n"
    "teach-frames builds a route from every K-th frame (scenes with too few objects are\n"
    "skipped) and stores it; localize prints, per K-th frame, the matched keyframe, score and\n"
    "localized flag as JSON lines. audit prints the route's weak stretches before it is flown\n"
    "(blind, few objects, look-alikes of a far part of the route; docs/api.md, Route audit), one\n"
    "line each, or with --json the whole audit with its self-similarity matrix; it exits 3 when a\n"
    "finding is severe (a repeat may fix on the wrong place). teach-frames locks DATA as `semvtr serve` does, so it "
    "is\n"
    "refused while a server uses DATA; localize only reads and runs beside one.\n\noptions:\n"
    "  --every K           use every K-th frame (default 1)\n"
    "  --fps F             frame rate of an image folder, for timestamps (default 30)\n"
    "  --data DIR          data directory holding routes/ (default semvtr-data)\n"
    "  --profile NAME      configuration profile, default or paper (default default)\n"
    "  --config FILE       configuration JSON applied on top of the profile\n"
    "  --audit-config FILE the audit's thresholds (JSON, keys of RouteAudit::Config)\n"
    "  --json              audit: the whole audit as one JSON object\n";

constexpr int kThumbnailWidth = 160;

struct RouteArgs {
  std::string name, route, video, frames, data = "semvtr-data", profile = "default", config_file;
  std::string audit_config_file;
  bool json = false;
  int every = 1;
  double fps = 30;
  DetectorConfig detector;
};

RouteArgs parse_route_args(const Args& args) {
  RouteArgs r;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (parse_detector_option(args, i, r.detector)) continue;
    if (a == "--name")
      r.name = option_value(args, i);
    else if (a == "--route")
      r.route = option_value(args, i);
    else if (a == "--video")
      r.video = option_value(args, i);
    else if (a == "--frames")
      r.frames = option_value(args, i);
    else if (a == "--data")
      r.data = option_value(args, i);
    else if (a == "--profile")
      r.profile = option_value(args, i);
    else if (a == "--config")
      r.config_file = option_value(args, i);
    else if (a == "--audit-config")
      r.audit_config_file = option_value(args, i);
    else if (a == "--json")
      r.json = true;
    else if (a == "--every")
      r.every = int_value(args, i);
    else if (a == "--fps")
      r.fps = number_value(args, i);
    else
      throw std::invalid_argument("unknown argument '" + a + "' (see --help)");
  }
  if (r.every < 1) throw std::invalid_argument("--every must be at least 1");
  r.detector = checked_detector_config(r.detector);
  return r;
}

// The profile with --config on top, keeping what the detector calls a landmark unless the file
// sets filter.min_confidence.
Config load_config(const RouteArgs& r) {
  const Config base = Config::named(r.profile);
  if (r.config_file.empty()) return with_landmark_floor(base, r.detector, nullptr);
  std::ifstream in(r.config_file);
  if (!in) throw std::invalid_argument("cannot read configuration '" + r.config_file + "'");
  const nlohmann::json patch = nlohmann::json::parse(in);
  return with_landmark_floor(apply_config_patch(base, patch), r.detector, patch);
}

// Each K-th frame of the source with its filtered scene.
template <class Fn> int for_each_scene(const RouteArgs& r, const Config& config, Fn&& fn) {
  FrameSource source(r.video, r.frames, r.fps);
  const auto detector = make_detector(r.detector);
  int frames = 0;
  while (auto frame = source.next()) {
    ++frames;
    if (frame->index % r.every != 0) continue;
    fn(*frame, filter_detections(detector->detect(frame->bgr), config.filter));
  }
  return frames;
}

std::vector<std::uint8_t> thumbnail(const cv::Mat& bgr) {
  cv::Mat small;
  const double s = double(kThumbnailWidth) / bgr.cols;
  cv::resize(bgr, small, cv::Size(), s, s, cv::INTER_AREA);
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", small, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80});
  return jpeg;
}

// A command that changes the store holds DATA's lock, as a server does: one writer per DATA.
DataDirLock lock_data_dir(const std::string& data) {
  try {
    return DataDirLock(data);
  } catch (const StoreError& e) {
    if (e.kind != StoreError::Kind::in_use) throw;
    throw StoreError(e.kind, std::string(e.what()) +
                                 "; while `semvtr serve` runs, change its routes through its REST API (/api/routes)");
  }
}

int teach_frames(const RouteArgs& r) {
  if (r.name.empty()) throw std::invalid_argument("teach-frames needs --name NAME");
  const DataDirLock lock = lock_data_dir(r.data);  // first: refused before anything is written
  const Config config = load_config(r);
  RouteStore store(r.data);
  const std::string id = store.make_id(r.name);
  std::unique_ptr<RouteWriter> writer;
  int skipped = 0;
  const int frames = for_each_scene(r, config, [&](const Frame& f, Scene scene) {
    if (!writer) writer = store.create(id, r.name, {f.bgr.cols, f.bgr.rows}, to_json(config));
    if (static_cast<int>(scene.objects.size()) < config.mission.min_objects_per_keyframe) {
      ++skipped;
      return;
    }
    Keyframe keyframe;  // a video knows no pose, heading, altitude or path length
    keyframe.scene = std::move(scene);
    keyframe.timestamp_s = f.t_s;
    writer->append(keyframe, thumbnail(f.bgr));
  });
  if (!writer) throw std::invalid_argument("the source has no frame");
  const nlohmann::json source = {
      {"video", r.video}, {"frames", r.frames}, {"every", r.every}, {"detector", to_json(r.detector)}};
  const RouteManifest m = writer->finish({{"taught_from", source}});
  std::cout << nlohmann::json{{"route", m.id},
                              {"name", m.name},
                              {"keyframes", m.keyframe_count},
                              {"frames", frames},
                              {"skipped_few_objects", skipped}}
                   .dump()
            << "\n";
  return m.keyframe_count > 0 ? 0 : 1;
}

int localize(const RouteArgs& r) {
  if (r.route.empty()) throw std::invalid_argument("localize needs --route ID");
  const Config config = load_config(r);
  // No lock: it only reads, and reads are safe beside a writer (manifests are replaced by rename,
  // a record being appended reads as a torn tail, a removed route as not found).
  const LoadedRoute loaded = RouteStore(r.data).load(r.route);
  for (const auto& w : loaded.warnings) std::cerr << "semvtr route localize: " << w << "\n";
  SequenceMatcher matcher(std::make_shared<const Route>(loaded.route), config.matcher, config.similarity, config.lens);
  for_each_scene(r, config, [&](const Frame& f, const Scene& scene) {
    const MatchResult m = matcher.add_observation(scene);
    std::cout << nlohmann::json{{"frame", f.index},
                                {"t", f.t_s},
                                {"objects", scene.objects.size()},
                                {"keyframe", m.index.value},
                                {"score", m.score},
                                {"localized", m.localized},
                                {"margin", m.margin},
                                {"velocity", m.velocity}}
                     .dump()
              << "\n";
  });
  return 0;
}

int audit(const RouteArgs& r) {
  if (r.route.empty()) throw std::invalid_argument("audit needs a route id: semvtr route audit ID");
  const Config config = load_config(r);
  RouteAudit::Config thresholds;
  if (!r.audit_config_file.empty()) {
    std::ifstream in(r.audit_config_file);
    if (!in) throw std::invalid_argument("cannot read the audit configuration '" + r.audit_config_file + "'");
    thresholds = audit_config_from_json(nlohmann::json::parse(in), r.audit_config_file);
  }
  // No lock: it only reads, as localize.
  const LoadedRoute loaded = RouteStore(r.data).load(r.route);
  for (const auto& w : loaded.warnings) std::cerr << "semvtr route audit: " << w << "\n";
  if (loaded.torn_tail) std::cerr << "semvtr route audit: " << *loaded.torn_tail << "\n";
  for (const auto& d : loaded.damaged) std::cerr << "semvtr route audit: " << d.message << "\n";
  const RouteAudit a = audit_route(loaded.route, config, thresholds);
  if (r.json) {
    nlohmann::json out = to_json(a);
    out["route"] = loaded.manifest.id;
    std::cout << out.dump() << "\n";
  } else {
    const auto worst = a.worst();
    std::cout << "route " << loaded.manifest.id << ": " << loaded.route.size() << " keyframes, " << a.findings.size()
              << " findings" << (worst ? ", worst " + std::string(to_string(*worst)) : "") << "\n";
    for (const auto& f : a.findings)
      std::cout << to_string(f.severity) << " " << to_string(f.kind) << " " << f.first << "-" << f.last << ": "
                << f.what << "; " << f.action << "\n";
  }
  return a.severe() ? 3 : 0;
}

}  // namespace

int run_route(const Args& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << kRouteHelp << "\ndetector options:\n" << kDetectorOptionsHelp;
    return args.empty() ? 2 : 0;
  }
  const Args rest(args.begin() + 1, args.end());
  if (args[0] == "teach-frames") return teach_frames(parse_route_args(rest));
  if (args[0] == "localize") return localize(parse_route_args(rest));
  if (args[0] == "audit") {
    // The id is the first argument after "audit" (not an option).
    Args options = rest;
    std::string id;
    if (!options.empty() && !options[0].starts_with("--")) id = options[0], options.erase(options.begin());
    RouteArgs parsed = parse_route_args(options);
    if (!id.empty()) parsed.route = id;
    return audit(parsed);
  }
  throw std::invalid_argument("unknown route command '" + args[0] + "' (see --help)");
}

}  // namespace semvtr::app
