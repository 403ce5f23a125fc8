// semvtr experiment: teach once in a simulated world, repeat N trials, measure.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "experiment/experiment.hpp"
#include "experiment/progress.hpp"
#include "experiment/sequence.hpp"
#include "experiment/worlds.hpp"
#include "options.hpp"
#include "semvtr/detector/mission_filter.hpp"

namespace semvtr::app {
namespace {

constexpr const char* kUsage =
    "usage: semvtr experiment --teach WORLD [--repeat WORLD] [--trials N] [--seed S]\n"
    "                         [--profile default|paper] [--config FILE] [--jobs J]\n"
    "                         [--record DIR] [--camera-latency-ms MS] [detector options] --out DIR\n"
    "Teaches once in --teach (a world file, or a built-in NAME / builtin:NAME), then runs N\n"
    "repeat trials in --repeat (default: the same world) from random starts, and writes\n"
    "DIR/results.json, DIR/report.md, DIR/trajectories.png, DIR/times.png, DIR/teach.jsonl (one\n"
    "line per keyframe), DIR/audit.json (the taught route's audit, as `semvtr route audit --json`)\n"
    "and DIR/trials/NNN.jsonl. --record FLIGHTS records each trial as a flight in\n"
    "FLIGHTS/flights/ (`semvtr replay` checks it or replays it under another configuration;\n"
    "results.json names each trial's flight). --camera-latency-ms MS (also with --days, --worlds) sets\n"
    "the worlds' camera latency: the mission sees each frame MS later (the Bebop 2's video\n"
    "takes about 200 ms); default the world's `camera.latency_ms`, 200 ms unless it says.\n"
    "\n"
    "       semvtr experiment --teach WORLD --days D [--repeat WORLD] [--trials T] [--seed S] [--profile P]\n"
    "                         [--config FILE] [--jobs J] [--drift-step M] [--drift-move F]\n"
    "                         [--drift-remove F] [--logs] --out DIR\n"
    "Sequence mode (multi-experience repeat): teaches once in WORLD, then repeats T trials\n"
    "(default 10) on each of days 0..D of a drifting copy of it (objects moved and removed a\n"
    "little more each day, lights changing; drawn from S), with the taught route alone and with\n"
    "the experiences kept so far (one kept after each day). Prints success and time per day for\n"
    "both; writes DIR/sequence.json, DIR/sequence.md, DIR/worlds/ (each day's world) and\n"
    "DIR/store/ (the route and its experiences). With --repeat WORLD every day after day 0 is\n"
    "WORLD (day 2: its repeat after one experience of it was kept). The drift: each mover drifts M metres a day\n"
    "(default 0.08), a share F of the objects moves (0.5), a share F is gone by day D (0.3).\n"
    "--logs: each trial's per-tick log in DIR/days/DD-single|with/trials/NNN.jsonl.\n"
    "\n"
    "       semvtr experiment --worlds KIND[,KIND...] [--count K] [--trials T] [--seed S]\n"
    "                         [--profile P] [--config FILE] [--jobs J] [--logs]\n"
    "                         [detector options] --out DIR\n"
    "Teaches and repeats T trials (default 10) in each of K generated worlds (default 20) per kind\n"
    "(`semvtr world kinds`; `all` for every kind), world seeds S..S+K-1, each world's run seeded\n"
    "with its world seed. Prints the per-kind table and the worst worlds with the commands that\n"
    "replay them; writes DIR/summary.json, DIR/summary.md, DIR/worlds/KIND-SEED.json and, with\n"
    "--logs, each world's full outputs under DIR/runs/KIND-SEED/.\n"
    "\n"
    "Progress on stderr (trials done, successes, elapsed, ETA).\n"
    "\n"
    "The real detector in the loop (both forms): with --model, every detector frame is rendered\n"
    "and the network reads it instead of the world's detector model; its result reaches the\n"
    "mission one latency later, at the rate it sustains (one frame in flight), while the\n"
    "simulation steps at the camera's rate and the vehicle holds its last command in between.\n"
    "With --jobs J > 1 each worker loads its own network and runs it on one thread.\n";

constexpr const char* kTimingHelp =
    "  --detector-latency-ms L  the detector's latency (default: measured, the median of 20\n"
    "                      frames rendered in the world, single-threaded)\n"
    "  --detector-rate-hz R  frames/s it sustains, at most 1000 / L (default: 1000 / L)\n";

int to_int(const std::string& flag, const std::string& v) {
  try {
    std::size_t used = 0;
    const long n = std::stol(v, &used);
    if (used != v.size() || n < 0 || n > 1000000) throw std::invalid_argument("");
    return static_cast<int>(n);
  } catch (const std::exception&) {
    throw std::invalid_argument(flag + " expects a whole number, got '" + v + "'");
  }
}

double to_double(const std::string& flag, const std::string& v) {
  try {
    std::size_t used = 0;
    const double x = std::stod(v, &used);
    if (used != v.size() || !(x >= 0)) throw std::invalid_argument("");
    return x;
  } catch (const std::exception&) {
    throw std::invalid_argument(flag + " expects a number of 0 or more, got '" + v + "'");
  }
}

// Every option of both forms (one world pair, or generated worlds).
struct Parsed {
  std::string teach, repeat, profile = "default", config_file, out, worlds, record;
  int trials = -1, count = 20, jobs = 1, days = -1;
  DriftConfig drift;
  std::uint64_t seed = 1;
  bool logs = false;
  DetectorConfig detector;
  bool model = false;           // --model given: a real detector in the loop
  std::string detector_option;  // the first detector option, for the error without --model
  double latency_ms = 0, rate_hz = 0;
  std::optional<double> camera_latency_ms;
};

// The profile with --config on top; with --model the filter keeps what the detector calls a
// landmark unless the file sets filter.min_confidence.
Config config_from(const Parsed& p) {
  Config c = Config::named(p.profile);
  nlohmann::json file;
  if (!p.config_file.empty()) {
    file = read_json_file(p.config_file);
    nlohmann::json j = file;
    if (!j.contains("profile")) j["profile"] = p.profile;
    try {
      c = config_from_json(j);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(p.config_file + ": " + e.what());
    }
  }
  return p.model ? with_landmark_floor(c, p.detector, file) : c;
}

// The world named by `name`, with the camera latency the command line asks for.
World world_for(const Parsed& p, const std::string& name) {
  World w = world_named(name);
  if (p.camera_latency_ms) w.camera.latency_ms = *p.camera_latency_ms;
  return w;
}

double positive(const std::string& flag, double v) {
  if (!(v > 0)) throw std::invalid_argument(flag + " expects a positive number");
  return v;
}

Parsed parse(const Args& args) {
  Parsed p;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--logs") {
      p.logs = true;
      continue;
    }
    if (a == "--detector-latency-ms" || a == "--detector-rate-hz") {
      (a == "--detector-rate-hz" ? p.rate_hz : p.latency_ms) = positive(a, number_value(args, i));
      if (p.detector_option.empty()) p.detector_option = a;
      continue;
    }
    if (parse_detector_option(args, i, p.detector)) {
      p.model = p.model || a == "--model";
      if (p.detector_option.empty()) p.detector_option = a;
      continue;
    }
    if (i + 1 >= args.size()) throw std::invalid_argument("'" + a + "' needs a value (see --help)");
    const std::string& v = args[++i];
    if (a == "--teach")
      p.teach = v;
    else if (a == "--repeat")
      p.repeat = v;
    else if (a == "--worlds")
      p.worlds = v;
    else if (a == "--days")
      p.days = std::max(1, to_int(a, v));
    else if (a == "--drift-step")
      p.drift.step_m = to_double(a, v);
    else if (a == "--drift-move")
      p.drift.move_share = std::clamp(to_double(a, v), 0.0, 1.0);
    else if (a == "--drift-remove")
      p.drift.remove_share = std::clamp(to_double(a, v), 0.0, 1.0);
    else if (a == "--count")
      p.count = std::max(1, to_int(a, v));
    else if (a == "--trials")
      p.trials = to_int(a, v);
    else if (a == "--seed")
      p.seed = static_cast<std::uint64_t>(to_int(a, v));
    else if (a == "--profile")
      p.profile = v;
    else if (a == "--config")
      p.config_file = v;
    else if (a == "--jobs")
      p.jobs = std::max(1, to_int(a, v));
    else if (a == "--out")
      p.out = v;
    else if (a == "--record")
      p.record = v;
    else if (a == "--camera-latency-ms") {
      p.camera_latency_ms = to_double(a, v);
      if (!(*p.camera_latency_ms >= 0)) throw std::invalid_argument("--camera-latency-ms expects milliseconds >= 0");
    } else
      throw std::invalid_argument("unknown option '" + a + "' (see --help)");
  }
  if (!p.model && !p.detector_option.empty())
    throw std::invalid_argument(p.detector_option + " needs --model (the real detector; see --help)");
  if (p.model) p.detector = checked_detector_config(p.detector);
  return p;
}

experiment::RealDetectorOptions real_detector(const Parsed& p) {
  experiment::RealDetectorOptions d;
  if (!p.model) return d;
  d.config = p.detector;
  d.make = [config = p.detector] { return make_detector(config); };
  d.latency_ms = p.latency_ms;
  d.rate_hz = p.rate_hz;
  return d;
}

// Trials done, successes, elapsed and ETA on stderr, in place on a terminal.
class TrialProgress {
 public:
  explicit TrialProgress(int total) : line_(std::cerr, isatty(STDERR_FILENO) == 1, total) {}
  void trial(const experiment::TrialResult& t) {
    successes_ += t.outcome == "success";
    line_.update(++done_, successes_, elapsed_s(), t.outcome + (t.detail.empty() ? "" : " (" + t.detail + ")"));
  }
  void note(const std::string& what) { line_.update(done_, successes_, elapsed_s(), what); }
  void finish() { line_.finish(); }

 private:
  double elapsed_s() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  experiment::ProgressLine line_;
  int done_ = 0, successes_ = 0;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

std::vector<WorldKind> kinds_from(const std::string& list) {
  std::vector<WorldKind> out;
  if (list == "all") {
    for (const auto& k : world_kinds()) out.push_back(k.kind);
    return out;
  }
  std::size_t from = 0;
  while (from <= list.size()) {
    const std::size_t comma = std::min(list.find(',', from), list.size());
    const std::string name = list.substr(from, comma - from);
    const auto kind = world_kind_named(name);
    if (!kind) throw std::invalid_argument("--worlds: unknown kind '" + name + "' (see semvtr world kinds)");
    out.push_back(*kind);
    from = comma + 1;
  }
  return out;
}

int run_worlds_experiment(const Parsed& p) {
  experiment::WorldsOptions o;
  o.kinds = kinds_from(p.worlds);
  o.count = p.count;
  o.trials = p.trials < 0 ? 10 : p.trials;
  o.seed = p.seed;
  o.jobs = p.jobs;
  o.config = config_from(p);
  o.config_args =
      p.config_file.empty() ? (p.profile == "default" ? "" : " --profile " + p.profile) : " --config " + p.config_file;
  o.out_dir = p.out;
  o.logs = p.logs;
  o.detector = real_detector(p);
  o.camera_latency_ms = p.camera_latency_ms;
  if (p.camera_latency_ms) {
    std::ostringstream ms;
    ms << *p.camera_latency_ms;
    o.config_args += " --camera-latency-ms " + ms.str();
  }
  std::filesystem::create_directories(o.out_dir);
  TrialProgress progress(static_cast<int>(o.kinds.size()) * o.count * o.trials);
  const auto result = experiment::run_worlds(
      o,
      [&](const experiment::WorldRun& w, int done, int total) {
        progress.note(w.name + " " + std::to_string(w.successes) + "/" + std::to_string(w.trials) + " (world " +
                      std::to_string(done) + "/" + std::to_string(total) + ")");
      },
      [&](const experiment::TrialResult& t, int, int) { progress.trial(t); });
  progress.finish();
  experiment::write_worlds_outputs(result, o);
  std::cout << experiment::summary_markdown(result, o) << "\nwrote " << o.out_dir
            << "/summary.json, summary.md, worlds/\n";
  return 0;
}

int run_sequence_experiment(const Parsed& p) {
  experiment::SequenceOptions o;
  o.world = world_for(p, p.teach);
  if (!p.repeat.empty()) o.repeat_world = world_for(p, p.repeat);
  o.config = config_from(p);
  o.drift = p.drift;
  o.drift.days = p.days;
  o.trials = p.trials < 0 ? 10 : p.trials;
  o.seed = p.seed;
  o.jobs = p.jobs;
  o.out_dir = p.out;
  o.logs = p.logs;
  std::filesystem::create_directories(o.out_dir);
  std::cerr << "teaching in " << o.world.name << ", then " << o.trials << " trials x 2 conditions on each of days 0.."
            << o.drift.days << " (" << o.jobs << " jobs)\n";
  TrialProgress progress(2 * o.trials * (o.drift.days + 1));
  const auto result = experiment::run_sequence(
      o,
      [&](const experiment::DayRun& d) {
        progress.note(d.world + ": " + std::to_string(d.experiences) + " experiences loaded");
        for (const auto& problem : d.problems) std::cerr << "\nwarning: " << problem << "\n";
      },
      [&](const experiment::TrialResult& t, int, int) { progress.trial(t); });
  progress.finish();
  experiment::write_sequence_outputs(result, o);
  std::cout << experiment::sequence_markdown(result, o) << "\nwrote " << o.out_dir
            << "/sequence.json, sequence.md, worlds/, store/\n";
  return 0;
}

int run_one_experiment(const Parsed& p) {
  experiment::Options o;
  o.trials = p.trials < 0 ? 10 : p.trials;
  o.seed = p.seed;
  o.jobs = p.jobs;
  o.teach_world = world_for(p, p.teach);
  o.repeat_world = p.repeat.empty() ? o.teach_world : world_for(p, p.repeat);
  o.config = config_from(p);
  o.out_dir = p.out;
  o.record_dir = p.record;
  o.detector = real_detector(p);
  const std::string& out = p.out;
  std::cerr << "teaching in " << o.teach_world.name << ", repeating " << o.trials << " trials in "
            << o.repeat_world.name << " (profile " << o.config.profile << ", " << o.jobs << " jobs"
            << (p.model ? ", detector " + p.detector.model_path : "") << ")\n";
  TrialProgress progress(o.trials);
  const auto result = experiment::run(o, [&](const experiment::TrialResult& t, int, int) { progress.trial(t); });
  progress.finish();
  if (result.detector)
    std::cout << "detector: " << result.detector->description << ", latency " << result.detector->latency_ms << " ms, "
              << result.detector->rate_hz << " frames/s (" << (result.detector->measured ? "measured" : "configured")
              << "); teach " << result.teach.detector_frames << " frames, " << result.teach.detections
              << " detections\n";
  experiment::write_outputs(result, o);
  const auto j = experiment::to_json(result, o);
  std::cout << "teach: " << j["teach"]["keyframes"] << " keyframes, " << j["teach"]["path_length_m"] << " m\n";
  for (const auto& b : j["teach"]["blind_stretches"]) {
    char text[160];
    std::snprintf(text, sizeof text, "warning: the teach saw almost nothing from %.1f to %.1f s (after keyframe %d)",
                  b["from_s"].get<double>(), b["to_s"].get<double>(), b["after_keyframe"].get<int>());
    std::cout << text << ": repeats get lost there\n";
  }
  std::cout << "summary: " << j["summary"].dump() << "\n"
            << "wrote " << out << "/results.json, report.md, trajectories.png, times.png, trials/\n";
  return 0;
}

}  // namespace

int run_experiment(const Args& args) {
  for (const auto& a : args)
    if (a == "--help" || a == "-h")
      return std::cout << kUsage << "\ndetector options:\n" << kDetectorOptionsHelp << kTimingHelp, 0;
  const Parsed p = parse(args);
  if (p.out.empty()) throw std::invalid_argument("--out is required (see --help)");
  if (!p.worlds.empty() && !p.record.empty()) throw std::invalid_argument("--record is for one world (--teach)");
  if (!p.worlds.empty()) {
    if (!p.teach.empty() || !p.repeat.empty()) throw std::invalid_argument("--worlds takes no --teach or --repeat");
    return run_worlds_experiment(p);
  }
  if (p.teach.empty()) throw std::invalid_argument("--teach or --worlds is required (see --help)");
  if (p.days > 0) {
    if (!p.record.empty() || p.model) throw std::invalid_argument("--days takes no --record or --model");
    return run_sequence_experiment(p);
  }
  return run_one_experiment(p);
}

}  // namespace semvtr::app
