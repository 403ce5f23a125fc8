#include "experiment/sequence.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "experiment/stats.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr::experiment {
namespace {

constexpr const char* kRouteId = "route";

std::vector<TrialResult> repeat_day(const SequenceOptions& options, int day, const World& world, const Route& route,
                                    bool record, const Progress& trial_progress) {
  Options o;
  if (options.logs) {
    char dir[32];
    std::snprintf(dir, sizeof dir, "/days/%02d-%s", day, record ? "with" : "single");
    o.out_dir = options.out_dir + dir;
  }
  o.teach_world = o.repeat_world = world;
  o.config = options.config;
  o.trials = options.trials;
  o.seed = options.seed;  // the same starts every day and in both conditions: only the place changes
  o.jobs = options.jobs;
  o.route = route;
  o.record_experiences = record;
  return run(o, trial_progress).trials;
}

World day_world(const SequenceOptions& options, int day) {
  if (day == 0 || !options.repeat_world) return drift_world(options.world, day, options.seed, options.drift);
  World w = *options.repeat_world;
  w.name += "-day-" + std::to_string(day);
  return w;
}

struct Figures {
  int successes = 0;
  double mean_time_s = 0;  // of the successful trials
};

Figures figures(const std::vector<TrialResult>& trials) {
  Figures f;
  std::vector<double> times;
  for (const auto& t : trials)
    if (t.outcome == "success") ++f.successes, times.push_back(t.completion_time_s);
  f.mean_time_s = mean(times);
  return f;
}

}  // namespace

SequenceResult run_sequence(const SequenceOptions& options, const DayProgress& progress,
                            const Progress& trial_progress) {
  if (options.out_dir.empty()) throw std::invalid_argument("the sequence experiment needs an output folder (--out)");
  const auto t0 = std::chrono::steady_clock::now();
  SequenceResult result;
  result.teach = teach(options.world, options.config, options.seed);
  if (result.teach.route.keyframes.empty())
    throw std::runtime_error("the teach in " + options.world.name + " recorded no keyframe");
  const std::filesystem::path store_dir = std::filesystem::path(options.out_dir) / "store";
  std::filesystem::remove_all(store_dir);  // a fresh series: no experience from an earlier run
  RouteStore store(store_dir);
  store.save(kRouteId, result.teach.route, to_json(options.config), {{"world", options.world.name}});
  for (int day = 0; day <= options.drift.days; ++day) {
    DayRun d;
    d.day = day;
    const World world = day_world(options, day);
    d.world = world.name;
    d.light = options.drift.lights && !options.repeat_world ? drift_light_level(day, options.seed) : 0.0;
    d.objects = static_cast<int>(world.objects.size());
    d.single = repeat_day(options, day, world, result.teach.route, false, trial_progress);
    LoadedExperiences loaded = store.load_experiences(kRouteId);
    d.problems = loaded.problems;
    d.experiences = static_cast<int>(loaded.experiences.size());
    Route route = result.teach.route;
    route.experiences = std::move(loaded.experiences);
    d.with = repeat_day(options, day, world, route, true, trial_progress);
    std::vector<std::string> ids;
    for (const auto& info : loaded.info) ids.push_back(info.id);
    for (const TrialResult& t : d.with) {
      std::vector<std::pair<std::string, std::int64_t>> wins;
      for (std::size_t e = 0; e < t.experience_wins.size() && e < ids.size(); ++e)
        wins.emplace_back(ids[e], t.experience_wins[e]);
      if (!ids.empty()) store.record_experience_use(kRouteId, ids, wins);
    }
    for (std::size_t k = 0; k < d.with.size(); ++k) {
      const TrialResult& t = d.with[k];
      if (t.outcome != "success" || !t.experience) continue;
      d.kept = store
                   .keep_experience(kRouteId, *t.experience,
                                    {{"day", day}, {"world", world.name}, {"light", d.light}, {"trial", k}})
                   .id;
      break;
    }
    d.pruned = store.prune_experiences(kRouteId);
    result.days.push_back(std::move(d));
    if (progress) progress(result.days.back());
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

nlohmann::json sequence_json(const SequenceResult& result, const SequenceOptions& options) {
  nlohmann::json days = nlohmann::json::array();
  const double reference = result.days.empty() ? 0 : figures(result.days.front().single).mean_time_s;
  const auto condition = [&](const std::vector<TrialResult>& trials) {
    const Figures f = figures(trials);
    nlohmann::json outcomes = nlohmann::json::array();
    for (const auto& t : trials) outcomes.push_back({{"outcome", t.outcome}, {"time_s", t.completion_time_s}});
    return nlohmann::json{
        {"successes", f.successes},
        {"trials", static_cast<int>(trials.size())},
        {"success_rate", trials.empty() ? 0.0 : static_cast<double>(f.successes) / static_cast<double>(trials.size())},
        {"mean_time_s", f.mean_time_s},
        {"time_vs_day0",
         reference > 0 && f.successes > 0 ? nlohmann::json(f.mean_time_s / reference - 1.0) : nlohmann::json()},
        {"trials_detail", outcomes}};
  };
  for (const DayRun& d : result.days)
    days.push_back({{"day", d.day},
                    {"world", d.world},
                    {"light", d.light},
                    {"objects", d.objects},
                    {"single_teach", condition(d.single)},
                    {"with_experiences", condition(d.with)},
                    {"experiences_loaded", d.experiences},
                    {"kept", d.kept},
                    {"pruned", d.pruned},
                    {"problems", d.problems}});
  return {{"teach_world", options.world.name},
          {"seed", options.seed},
          {"trials_per_day", options.trials},
          {"days", options.drift.days},
          {"keyframes", result.teach.route.size()},
          {"drift",
           {{"move_share", options.drift.move_share},
            {"step_m", options.drift.step_m},
            {"remove_share", options.drift.remove_share},
            {"lights", options.drift.lights}}},
          {"day0_mean_time_s", reference},
          {"wall_s", result.wall_s},
          {"per_day", days}};
}

std::string sequence_markdown(const SequenceResult& result, const SequenceOptions& options) {
  std::ostringstream out;
  const double reference = result.days.empty() ? 0 : figures(result.days.front().single).mean_time_s;
  out << "# Sequence: " << options.world.name << ", " << options.drift.days << " days of drift, " << options.trials
      << " trials per day and condition, seed " << options.seed << "\n\n"
      << "| day | objects | light | single teach: success | time (vs day 0) | with experiences: success | time (vs day "
         "0) | loaded | kept |\n"
      << "|---|---|---|---|---|---|---|---|---|\n";
  const auto cell = [&](const std::vector<TrialResult>& trials) {
    const Figures f = figures(trials);
    char text[96];
    if (f.successes == 0)
      std::snprintf(text, sizeof text, "%d/%zu | -", f.successes, trials.size());
    else
      std::snprintf(text, sizeof text, "%d/%zu | %.1f s (%+.1f %%)", f.successes, trials.size(), f.mean_time_s,
                    reference > 0 ? 100.0 * (f.mean_time_s / reference - 1.0) : 0.0);
    return std::string(text);
  };
  for (const DayRun& d : result.days) {
    char light[16];
    std::snprintf(light, sizeof light, "%.2f", d.light);
    out << "| " << d.day << " | " << d.objects << " | " << light << " | " << cell(d.single) << " | " << cell(d.with)
        << " | " << d.experiences << " | " << (d.kept.empty() ? "-" : "yes") << " |\n";
  }
  int single = 0, with = 0, n = 0;
  for (const DayRun& d : result.days)
    single += figures(d.single).successes, with += figures(d.with).successes, n += static_cast<int>(d.single.size());
  out << "\nOverall: single teach " << single << "/" << n << ", with experiences " << with << "/" << n << " ("
      << result.wall_s << " s wall).\n";
  return out.str();
}

void write_sequence_outputs(const SequenceResult& result, const SequenceOptions& options) {
  const std::string& dir = options.out_dir;
  std::filesystem::create_directories(dir + "/worlds");
  for (const DayRun& d : result.days)
    std::ofstream(dir + "/worlds/" + d.world + ".json") << to_json(day_world(options, d.day)).dump(1) << '\n';
  std::ofstream(dir + "/sequence.json") << sequence_json(result, options).dump(2) << '\n';
  std::ofstream(dir + "/sequence.md") << sequence_markdown(result, options);
}

}  // namespace semvtr::experiment
