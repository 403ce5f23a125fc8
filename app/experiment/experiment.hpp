#pragma once
// The experiment runner: teach once in a simulated world, repeat N trials (in the same world or
// a variant) from random starts, and measure what the paper measured.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/detector_feed.hpp"
#include "semvtr/core/config.hpp"
#include "semvtr/core/experience.hpp"
#include "semvtr/core/types.hpp"
#include "semvtr/detector/detector.hpp"
#include "semvtr/drone/world.hpp"
#include "semvtr/storage/flight_recorder.hpp"

namespace semvtr::experiment {

struct TeachResult {
  Route route;
  std::vector<Pose> path;  // the flown teach path, one pose per tick
  double path_length_m = 0;
  double duration_s = 0;
  int detector_frames = 0;  // frames the detector read
  long detections = 0;      // objects it reported in them
};

// Flies the world's teach path with the autopilot and records keyframes on the way; `real`
// (optional) reads rendered frames instead of the world's detector model.
TeachResult teach(const World& world, const Config& config, std::uint64_t seed, const DetectorInLoop* real = nullptr);
// The same teach with `real.detector` and `more` reading its frames at once, one thread each
// (the autopilot's commands do not depend on what is seen, so the frames are known before any
// is read): the route is the one teach() records with `real` alone.
TeachResult teach(const World& world, const Config& config, std::uint64_t seed, const DetectorInLoop& real,
                  const std::vector<Detector*>& more);

struct TrialResult {
  std::uint64_t seed = 0;
  Pose start;
  std::string outcome;  // success | wrong_end | timeout | collision | left_arena
  std::string detail;   // the simulator's or the mission's reason
  double endpoint_error_m = 0;
  double completion_time_s = 0;
  double relocalized_after_s = -1;  // -1: never
  double route_fraction = 0;
  std::vector<Pose> path;   // true poses, one per tick
  int detector_frames = 0;  // frames the detector read
  long detections = 0;      // objects it reported in them
  std::string flight;       // the recorded flight's id (Options::record_dir), else empty
  // With Options::record_experiences: the repeat as an experience of the route, and per route
  // experience the observations it matched best (ExperienceRecorder).
  std::optional<Experience> experience;
  std::vector<std::int64_t> experience_wins;
};

// One repeat trial; `log` (optional) receives one JSON line per mission observation (per tick
// with the world's detector model); `real` as for teach(); `flight` (optional) records every
// observation and the outcome (no camera images: the world's model renders none);
// `experience` (optional) records the repeat as an experience of `route` (experience.hpp).
TrialResult run_trial(const World& world, const Route& route, const Config& config, std::uint64_t seed,
                      std::ostream* log = nullptr, const DetectorInLoop* real = nullptr,
                      FlightRecorder* flight = nullptr, ExperienceRecorder* experience = nullptr);

// A real detector in the loop (`semvtr experiment --model`): each detector frame is rendered
// and read by it, on the timing of detector_schedule.hpp, instead of the world's model.
struct RealDetectorOptions {
  // Loads one detector; called once per worker thread. Empty: the world's detector model.
  std::function<std::unique_ptr<Detector>()> make;
  DetectorConfig config;  // what `make` loads, for the records
  double latency_ms = 0;  // > 0: configured; 0: measured before the run (median of 20 frames)
  double rate_hz = 0;     // sustainable frames/s, > 0: configured; 0: 1000 / latency_ms
};

// The detector a run used and its timing, for the records.
struct DetectorRecord {
  std::string description;  // Detector::describe()
  DetectorConfig config;
  double latency_ms = 0, rate_hz = 0;
  bool measured = false;  // else configured
  double render_ms = 0;   // median time to render a frame, when measured
};

// The detector's description and timing: configured, or measured on `world` (median of 20 frames).
// Throws std::invalid_argument when a configured rate is faster than the latency allows.
DetectorRecord detector_record(const RealDetectorOptions& options, Detector& detector, const World& world);

struct Options {
  World teach_world, repeat_world;
  Config config;
  int trials = 10;
  std::uint64_t seed = 1;
  int jobs = 1;
  std::string out_dir;  // empty: write nothing
  RealDetectorOptions detector;
  // Non-empty: each trial is recorded as a flight in record_dir/flights/ (semvtr replay).
  std::string record_dir;
  // Set: repeat this route (with its experiences) instead of teaching one in teach_world.
  std::optional<Route> route;
  bool record_experiences = false;  // each trial's TrialResult::experience
};

struct Result {
  TeachResult teach;
  std::vector<TrialResult> trials;
  double wall_s = 0;
  std::optional<DetectorRecord> detector;  // with a real detector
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
