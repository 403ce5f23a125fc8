#pragma once
// Success over many generated worlds (issue 16): for each kind, K worlds of seeds S..S+K-1, each
// taught once and repeated T trials by the experiment runner (experiment.hpp) with the world's
// seed as the run's seed, so one world's figures replay with
//   semvtr world generate --kind KIND --seed N --out w.json &&
//   semvtr experiment --teach w.json --trials T --seed N --out DIR

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/experiment.hpp"
#include "semvtr/core/config.hpp"
#include "semvtr/drone/world_generator.hpp"

namespace semvtr::experiment {

struct WorldsOptions {
  std::vector<WorldKind> kinds;
  int count = 20;          // worlds per kind
  int trials = 10;         // repeat trials per world
  std::uint64_t seed = 1;  // the first world seed
  int jobs = 1;
  Config config;
  std::string config_args;       // how the command line chose `config` (" --profile paper"), for replays
  std::string out_dir;           // empty: write nothing
  bool logs = false;             // also each world's full experiment outputs, under out_dir/runs/
  RealDetectorOptions detector;  // empty `make`: each world's detector model
  // Set: every world's camera.latency_ms (else the generator's default).
  std::optional<double> camera_latency_ms;
};

// One world's figures.
struct WorldRun {
  WorldKind kind = WorldKind::room;
  std::uint64_t seed = 0;
  std::string name;
  int keyframes = 0;
  double path_length_m = 0;
  int blind_stretches = 0;  // as the teach reports them (blind_stretches)
  double success_radius_m = 0;
  int trials = 0, successes = 0;
  std::map<std::string, int> outcomes;     // success, wrong_end, timeout, collision, left_arena
  std::vector<double> success_errors_m;    // endpoint errors of the successful trials
  int detector_frames = 0;                 // read in the teach and all trials
  long detections = 0;                     // reported in them
  std::optional<DetectorRecord> detector;  // with a real detector: its timing in this world
};

struct WorldsResult {
  std::vector<WorldRun> worlds;  // in kind order, then seed order
  double wall_s = 0;
};

using WorldsProgress = std::function<void(const WorldRun&, int done, int total)>;
// `trial_progress` is called after each trial of each world (done and total of that world).
WorldsResult run_worlds(const WorldsOptions& options, const WorldsProgress& progress = {},
                        const Progress& trial_progress = {});

// The command lines that regenerate one world and replay its trials.
std::string replay_command(const WorldRun& world, const WorldsOptions& options);
// Per world, per kind and overall: successes, rates, median endpoint errors, outcome counts; the
// worst worlds with their replay commands.
nlohmann::json summary_json(const WorldsResult& result, const WorldsOptions& options);
// The per-kind table, the overall line and the worst worlds, Markdown.
std::string summary_markdown(const WorldsResult& result, const WorldsOptions& options);
// out_dir/summary.json, out_dir/summary.md and out_dir/worlds/<name>.json.
void write_worlds_outputs(const WorldsResult& result, const WorldsOptions& options);

}  // namespace semvtr::experiment
