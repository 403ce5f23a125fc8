#pragma once
// The sequence experiment (issue 20): teach once, then repeat through a series of days of a
// drifting place (world_drift.hpp), keeping an experience after each day, and compare success
// and time per day with the single teach against the teach with the experiences kept so far.
//
// Each day runs the same T trials (the same starts and simulator seeds every day) twice: with the taught
// route alone, and with the route and its experiences as the store loads them. After the day,
// the first successful trial with experiences is kept as an experience (RouteStore, in
// out_dir/store), each trial's use of the experiences is counted and the store prunes by its
// rule (ExperiencePruning defaults).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/experiment.hpp"
#include "semvtr/drone/world_drift.hpp"

namespace semvtr::experiment {

struct SequenceOptions {
  World world;  // day 0, where the route is taught
  Config config;
  DriftConfig drift;       // drift.days: the days after day 0
  int trials = 10;         // per day and condition
  std::uint64_t seed = 1;  // the teach, the drift and the trials
  int jobs = 1;
  std::string out_dir;  // required: the store lives in out_dir/store
  // Set: every day after day 0 is this world instead of a drift of `world` (e.g. Experiment II's
  // moved or spotlight world: day 2 is its repeat after one experience of it was kept).
  std::optional<World> repeat_world;
  // Each trial's per-tick log in out_dir/days/DAY-single|with/trials/NNN.jsonl (as a one-world run's).
  bool logs = false;
};

struct DayRun {
  int day = 0;
  std::string world;
  double light = 0;                       // drift_light_level
  int objects = 0;                        // left in the world
  std::vector<TrialResult> single, with;  // the teach alone; the teach and the experiences
  int experiences = 0;                    // loaded for `with`
  std::string kept;                       // the experience kept after the day ("" when no trial succeeded)
  std::vector<std::string> pruned;
  std::vector<std::string> problems;  // experiences the store skipped
};

struct SequenceResult {
  TeachResult teach;
  std::vector<DayRun> days;  // day 0 .. drift.days
  double wall_s = 0;
};

using DayProgress = std::function<void(const DayRun&)>;
SequenceResult run_sequence(const SequenceOptions& options, const DayProgress& progress = {},
                            const Progress& trial_progress = {});

// Per day: successes and mean time of the successful trials per condition, the time against
// day 0's (single teach), the experiences loaded and kept.
nlohmann::json sequence_json(const SequenceResult& result, const SequenceOptions& options);
std::string sequence_markdown(const SequenceResult& result, const SequenceOptions& options);
// out_dir/sequence.json, out_dir/sequence.md, out_dir/worlds/<day world>.json.
void write_sequence_outputs(const SequenceResult& result, const SequenceOptions& options);

}  // namespace semvtr::experiment
