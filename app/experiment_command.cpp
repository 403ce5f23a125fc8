// semvtr experiment: teach once in a simulated world, repeat N trials, measure.

#include <cstdio>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "experiment/experiment.hpp"

namespace semvtr::app {
namespace {

constexpr const char* kUsage =
    "usage: semvtr experiment --teach WORLD.json [--repeat WORLD.json] [--trials N] [--seed S]\n"
    "                         [--profile default|paper] [--config FILE] [--jobs J] --out DIR\n"
    "Teaches once in --teach (a world file, or builtin:NAME), then runs N repeat trials in\n"
    "--repeat (default: the same world) from random starts, and writes DIR/results.json,\n"
    "DIR/report.md, DIR/trajectories.png, DIR/times.png, DIR/teach.jsonl (one line per keyframe)\n"
    "and DIR/trials/NNN.jsonl.\n";

World world_from(const std::string& spec) {
  if (spec.rfind("builtin:", 0) == 0) return builtin_world(spec.substr(8));
  return load_world(spec);
}

Config config_from(const std::string& profile, const std::string& file) {
  if (file.empty()) return Config::named(profile);
  std::ifstream in(file);
  if (!in) throw std::invalid_argument("cannot open configuration file '" + file + "'");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(file + ": not valid JSON: " + e.what());
  }
  if (!j.contains("profile")) j["profile"] = profile;
  try {
    return config_from_json(j);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(file + ": " + e.what());
  }
}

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

}  // namespace

int run_experiment(const Args& args) {
  std::string teach, repeat, profile = "default", config_file, out;
  experiment::Options o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") return std::cout << kUsage, 0;
    if (i + 1 >= args.size()) throw std::invalid_argument("'" + a + "' needs a value (see --help)");
    const std::string& v = args[++i];
    if (a == "--teach") teach = v;
    else if (a == "--repeat") repeat = v;
    else if (a == "--trials") o.trials = to_int(a, v);
    else if (a == "--seed") o.seed = static_cast<std::uint64_t>(to_int(a, v));
    else if (a == "--profile") profile = v;
    else if (a == "--config") config_file = v;
    else if (a == "--jobs") o.jobs = std::max(1, to_int(a, v));
    else if (a == "--out") out = v;
    else throw std::invalid_argument("unknown option '" + a + "' (see --help)");
  }
  if (teach.empty() || out.empty()) throw std::invalid_argument("--teach and --out are required (see --help)");
  o.teach_world = world_from(teach);
  o.repeat_world = repeat.empty() ? o.teach_world : world_from(repeat);
  o.config = config_from(profile, config_file);
  o.out_dir = out;
  std::cerr << "teaching in " << o.teach_world.name << ", repeating " << o.trials << " trials in "
            << o.repeat_world.name << " (profile " << o.config.profile << ", " << o.jobs << " jobs)\n";
  int successes = 0;
  const auto result = experiment::run(o, [&](const experiment::TrialResult& t, int done, int total) {
    successes += t.outcome == "success";
    std::cerr << "\r[" << done << "/" << total << "] " << successes << " successes; last: " << t.outcome
              << (t.detail.empty() ? "" : " (" + t.detail + ")") << "            " << std::flush;
  });
  std::cerr << "\n";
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

}  // namespace semvtr::app
