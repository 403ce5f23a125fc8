#include "experiment/worlds.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>

#include "experiment/experiment.hpp"
#include "semvtr/core/mission.hpp"

namespace semvtr::experiment {
namespace {

WorldRun summarize_world(WorldKind kind, std::uint64_t seed, const World& world, const Result& r,
                         const Config& config) {
  WorldRun w;
  w.kind = kind;
  w.seed = seed;
  w.name = world.name;
  w.keyframes = static_cast<int>(r.teach.route.size());
  w.path_length_m = r.teach.path_length_m;
  w.blind_stretches = static_cast<int>(blind_stretches(r.teach.route, config.mission).size());
  w.success_radius_m = world.repeat.success_radius_m;
  for (const char* o : {"success", "wrong_end", "timeout", "collision", "left_arena"}) w.outcomes[o] = 0;
  for (const auto& t : r.trials) {
    ++w.trials;
    ++w.outcomes[t.outcome];
    if (t.outcome == "success") ++w.successes, w.success_errors_m.push_back(t.endpoint_error_m);
    w.detector_frames += t.detector_frames;
    w.detections += t.detections;
  }
  w.detector_frames += r.teach.detector_frames;
  w.detections += r.teach.detections;
  w.detector = r.detector;
  return w;
}

}  // namespace

WorldsResult run_worlds(const WorldsOptions& options, const WorldsProgress& progress, const Progress& trial_progress) {
  const auto t0 = std::chrono::steady_clock::now();
  WorldsResult result;
  const int total = static_cast<int>(options.kinds.size()) * options.count;
  for (const WorldKind kind : options.kinds)
    for (int k = 0; k < options.count; ++k) {
      const std::uint64_t seed = options.seed + static_cast<std::uint64_t>(k);
      Options o;
      o.teach_world = o.repeat_world = generate_world(kind, seed);
      if (options.camera_latency_ms)
        o.teach_world.camera.latency_ms = o.repeat_world.camera.latency_ms = *options.camera_latency_ms;
      o.config = options.config;
      o.trials = options.trials;
      o.seed = seed;
      o.jobs = options.jobs;
      o.detector = options.detector;
      if (options.logs) o.out_dir = options.out_dir + "/runs/" + o.teach_world.name;
      const Result r = run(o, trial_progress);
      if (options.logs) write_outputs(r, o);
      result.worlds.push_back(summarize_world(kind, seed, o.teach_world, r, options.config));
      if (progress) progress(result.worlds.back(), static_cast<int>(result.worlds.size()), total);
    }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

std::string replay_command(const WorldRun& w, const WorldsOptions& options) {
  const std::string kind(world_kind_info(w.kind).name), seed = std::to_string(w.seed);
  return "semvtr world generate --kind " + kind + " --seed " + seed + " --out " + w.name +
         ".json && semvtr experiment --teach " + w.name + ".json --trials " + std::to_string(options.trials) +
         " --seed " + seed + options.config_args + " --jobs 2 --out /tmp/" + w.name;
}

void write_worlds_outputs(const WorldsResult& result, const WorldsOptions& options) {
  const std::string& dir = options.out_dir;
  std::filesystem::create_directories(dir + "/worlds");
  for (const auto& w : result.worlds)
    std::ofstream(dir + "/worlds/" + w.name + ".json") << to_json(generate_world(w.kind, w.seed)).dump(1) << '\n';
  std::ofstream(dir + "/summary.json") << summary_json(result, options).dump(2) << '\n';
  std::ofstream(dir + "/summary.md") << summary_markdown(result, options);
}

}  // namespace semvtr::experiment
