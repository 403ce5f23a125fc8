#pragma once
// The experiment runner: teach once in a simulated world, repeat N trials (in the same world or
// a variant) from random starts, and measure what the paper measured.

#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "semvtr/core/config.hpp"
#include "semvtr/core/types.hpp"
#include "semvtr/drone/world.hpp"

namespace semvtr::experiment {

struct TeachResult {
  Route route;
  std::vector<Pose> path;  // the flown teach path, one pose per tick
  double path_length_m = 0;
  double duration_s = 0;
};

// Flies the world's teach path with the autopilot and records keyframes on the way.
TeachResult teach(const World& world, const Config& config, std::uint64_t seed);

struct TrialResult {
  std::uint64_t seed = 0;
  Pose start;
  std::string outcome;  // success | wrong_end | timeout | collision | left_arena
  std::string detail;   // the simulator's or the mission's reason
  double endpoint_error_m = 0;
  double completion_time_s = 0;
  double relocalized_after_s = -1;  // -1: never
  double route_fraction = 0;
  std::vector<Pose> path;  // true poses, one per tick
};

// One repeat trial; `log` (optional) receives one JSON line per control tick.
TrialResult run_trial(const World& world, const Route& route, const Config& config,
                      std::uint64_t seed, std::ostream* log = nullptr);

struct Options {
  World teach_world, repeat_world;
  Config config;
  int trials = 10;
  std::uint64_t seed = 1;
  int jobs = 1;
  std::string out_dir;  // empty: write nothing
};

struct Result {
  TeachResult teach;
  std::vector<TrialResult> trials;
  double wall_s = 0;
};

using Progress = std::function<void(const TrialResult&, int done, int total)>;
Result run(const Options& options, const Progress& progress = {});

// results.json as the issue specifies it (plus a few more keys).
nlohmann::json to_json(const Result& result, const Options& options);
std::string report_markdown(const Result& result, const Options& options);
// Top-down plot like the paper's and the completion-time histogram, PNG.
void plot_trajectories(const Result& result, const World& world, const std::string& path);
void plot_times(const Result& result, const std::string& path);
// Everything into options.out_dir: results.json, report.md, the plots, trials/NNN.jsonl.
void write_outputs(const Result& result, const Options& options);

}  // namespace semvtr::experiment
