// The multi-world summary: per world, per kind, overall (worlds.hpp).

#include <algorithm>
#include <sstream>

#include "experiment/stats.hpp"
#include "experiment/worlds.hpp"

namespace semvtr::experiment {
namespace {

constexpr int kWorstShown = 5;
constexpr double kWorldFloor = 0.7;  // issue 16: no world below 70 %
const char* const kFailures[] = {"wrong_end", "timeout", "collision", "left_arena"};

double rate(int successes, int trials) { return trials ? static_cast<double>(successes) / trials : 0; }
double rate(const WorldRun& w) { return rate(w.successes, w.trials); }

// Worlds summed: a kind's, or all of them.
struct Tally {
  int worlds = 0, trials = 0, successes = 0, below_floor = 0;
  std::map<std::string, int> outcomes;
  std::vector<double> errors;
  const WorldRun* worst = nullptr;

  void add(const WorldRun& w) {
    ++worlds;
    trials += w.trials;
    successes += w.successes;
    below_floor += rate(w) < kWorldFloor;
    for (const auto& [k, v] : w.outcomes) outcomes[k] += v;
    errors.insert(errors.end(), w.success_errors_m.begin(), w.success_errors_m.end());
    if (!worst || rate(w) < rate(*worst)) worst = &w;
  }
  nlohmann::json json() const {
    return {{"worlds", worlds},
            {"trials", trials},
            {"successes", successes},
            {"success_rate", rate(successes, trials)},
            {"median_endpoint_error_m", median(errors)},
            {"outcomes", outcomes},
            {"worlds_below_70pct", below_floor},
            {"worst_world", worst ? worst->name : ""}};
  }
};

std::string kind_name(WorldKind k) { return std::string(world_kind_info(k).name); }

// In the order the kinds were asked for.
std::vector<std::pair<std::string, Tally>> per_kind(const WorldsResult& r, const WorldsOptions& o) {
  std::vector<std::pair<std::string, Tally>> out;
  for (auto k : o.kinds) out.emplace_back(kind_name(k), Tally{});
  for (const auto& w : r.worlds)
    for (auto& [name, t] : out)
      if (name == kind_name(w.kind)) t.add(w);
  return out;
}

Tally overall(const WorldsResult& r) {
  Tally t;
  for (const auto& w : r.worlds) t.add(w);
  return t;
}

// The worlds with a failure, lowest success first, then the larger median error.
std::vector<const WorldRun*> worst_worlds(const WorldsResult& r) {
  std::vector<const WorldRun*> out;
  for (const auto& w : r.worlds)
    if (w.successes < w.trials) out.push_back(&w);
  std::stable_sort(out.begin(), out.end(), [](const WorldRun* a, const WorldRun* b) {
    return rate(*a) != rate(*b) ? rate(*a) < rate(*b) : median(a->success_errors_m) > median(b->success_errors_m);
  });
  out.resize(std::min<std::size_t>(out.size(), kWorstShown));
  return out;
}

nlohmann::json world_json(const WorldRun& w, const WorldsOptions& o) {
  return {{"kind", kind_name(w.kind)},
          {"seed", w.seed},
          {"name", w.name},
          {"keyframes", w.keyframes},
          {"path_length_m", w.path_length_m},
          {"blind_stretches", w.blind_stretches},
          {"success_radius_m", w.success_radius_m},
          {"trials", w.trials},
          {"successes", w.successes},
          {"success_rate", rate(w)},
          {"median_endpoint_error_m", median(w.success_errors_m)},
          {"outcomes", w.outcomes},
          {"replay", replay_command(w, o)},
          {"detector_frames", w.detector_frames},
          {"detections", w.detections},
          {"detector_latency_ms", w.detector ? nlohmann::json(w.detector->latency_ms) : nlohmann::json()},
          {"detector_rate_hz", w.detector ? nlohmann::json(w.detector->rate_hz) : nlohmann::json()}};
}

std::string failures_text(const std::map<std::string, int>& outcomes) {
  std::string out;
  for (const char* f : kFailures)
    if (const auto it = outcomes.find(f); it != outcomes.end() && it->second > 0)
      out += (out.empty() ? "" : ", ") + std::string(f) + " " + std::to_string(it->second);
  return out.empty() ? "no failure" : out;
}

// The detector the worlds were run with: its configuration, and its timing over the worlds.
nlohmann::json detector_summary(const WorldsResult& r, const WorldsOptions& o) {
  int frames = 0;
  long detections = 0;
  std::vector<double> latency, rate;
  for (const auto& w : r.worlds) {
    frames += w.detector_frames, detections += w.detections;
    if (w.detector) latency.push_back(w.detector->latency_ms), rate.push_back(w.detector->rate_hz);
  }
  nlohmann::json j = {{"frames", frames}, {"detections", detections}};
  if (!o.detector.make) {
    j.update({{"kind", "world_model"}, {"timing", "world"}});
    return j;
  }
  const DetectorConfig& c = o.detector.config;
  j.update({{"kind", kind_name(c.kind)},
            {"model", c.model_path},
            {"threshold", c.confidence_threshold},
            {"input_width", c.input_width},
            {"input_height", c.input_height},
            {"timing", o.detector.latency_ms > 0 || o.detector.rate_hz > 0 ? "configured" : "measured per world"},
            {"median_latency_ms", median(latency)},
            {"median_rate_hz", median(rate)}});
  return j;
}

std::string detector_line(const nlohmann::json& d) {
  std::ostringstream md;
  md.setf(std::ios::fixed);
  md.precision(1);
  if (d["kind"] == "world_model")
    md << "Detector: each world's detector model";
  else
    md << "Detector: " << d["kind"].get<std::string>() << " " << d["model"].get<std::string>() << " "
       << d["input_width"].get<int>() << "x" << d["input_height"].get<int>() << ", threshold "
       << d["threshold"].get<double>() << ", latency " << d["median_latency_ms"].get<double>() << " ms, "
       << d["median_rate_hz"].get<double>() << " frames/s (" << d["timing"].get<std::string>() << ", medians)";
  md << "; " << d["frames"].get<int>() << " detector frames, " << d["detections"].get<long>() << " detections.\n\n";
  return md.str();
}

void table_row(std::ostream& md, const std::string& label, const Tally& t) {
  md << "| " << label << " | " << t.worlds << " | " << t.successes << "/" << t.trials << " | "
     << 100 * rate(t.successes, t.trials) << " % | " << median(t.errors);
  for (const char* f : kFailures) md << " | " << (t.outcomes.count(f) ? t.outcomes.at(f) : 0);
  md << " | " << t.below_floor << " | " << (t.worst ? t.worst->name : "") << " |\n";
}

}  // namespace

nlohmann::json summary_json(const WorldsResult& r, const WorldsOptions& o) {
  nlohmann::json kinds = nlohmann::json::array(), worlds = nlohmann::json::array(), worst = nlohmann::json::array();
  for (auto k : o.kinds) kinds.push_back(kind_name(k));
  for (const auto& w : r.worlds) worlds.push_back(world_json(w, o));
  for (const auto* w : worst_worlds(r))
    worst.push_back(
        {{"name", w->name}, {"success_rate", rate(*w)}, {"outcomes", w->outcomes}, {"replay", replay_command(*w, o)}});
  nlohmann::json by_kind = nlohmann::json::object();
  for (const auto& [name, t] : per_kind(r, o)) by_kind[name] = t.json();
  return {{"kinds", kinds},
          {"count", o.count},
          {"trials", o.trials},
          {"first_seed", o.seed},
          {"last_seed", o.seed + static_cast<std::uint64_t>(std::max(0, o.count - 1))},
          {"profile", o.config.profile},
          {"worlds", worlds},
          {"per_kind", by_kind},
          {"overall", overall(r).json()},
          {"worst_worlds", worst},
          {"wall_s", r.wall_s},
          {"detector", detector_summary(r, o)}};
}

std::string summary_markdown(const WorldsResult& r, const WorldsOptions& o) {
  std::ostringstream md;
  md.setf(std::ios::fixed);
  md.precision(2);
  md << "Generated worlds: " << o.count << " per kind, world seeds " << o.seed << "-"
     << o.seed + static_cast<std::uint64_t>(std::max(0, o.count - 1)) << ", " << o.trials << " trials each, profile "
     << o.config.profile << " (" << r.wall_s << " s).\n\n"
     << detector_line(detector_summary(r, o))
     << "| kind | worlds | successes | rate | median error (m) | wrong_end | timeout | collision | left_arena | worlds "
        "< 70 % | worst world |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, t] : per_kind(r, o)) table_row(md, name, t);
  table_row(md, "**all**", overall(r));
  md << "\nWorst worlds" << (worst_worlds(r).empty() ? ": none failed\n" : ":\n");
  for (const auto* w : worst_worlds(r))
    md << "- " << w->name << ": " << w->successes << "/" << w->trials << " (" << failures_text(w->outcomes) << "): `"
       << replay_command(*w, o) << "`\n";
  return md.str();
}

}  // namespace semvtr::experiment
