// semvtr replay FLIGHT: the recorded inputs of a flight fed to the mission again, every decision
// checked; with --config, the same flight under another configuration.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "semvtr/core/config.hpp"
#include "semvtr/storage/flight_replay.hpp"
#include "semvtr/storage/flight_store.hpp"

namespace semvtr::app {
namespace {

constexpr const char* kReplayHelp =
    "usage: semvtr replay FLIGHT [--config FILE] [--data DIR] [--json]\n"
    "Feeds a recorded flight's inputs (detections, telemetry) to the mission again and checks\n"
    "that every decision (state, command, match, keyframe, event, explanation) comes back\n"
    "exactly. FLIGHT is a .flight file or a flight id in DIR/flights/. Exits 0 when every\n"
    "decision is reproduced, 1 at a difference (it prints the first and how many ticks differ),\n"
    "2 for a flight or configuration that cannot be read.\n\noptions:\n"
    "  --config FILE  configuration JSON applied on top of the recorded one (keys it leaves out\n"
    "                 keep the recorded values): how would this tuning have flown this flight?\n"
    "  --data DIR     data directory holding flights/ (default semvtr-data)\n"
    "  --json         the result as one JSON object\n";

struct ReplayArgs {
  std::string flight, config_file, data = "semvtr-data";
  bool json = false;
};

ReplayArgs parse_replay_args(const Args& args) {
  ReplayArgs r;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--config")
      r.config_file = option_value(args, i);
    else if (a == "--data")
      r.data = option_value(args, i);
    else if (a == "--json")
      r.json = true;
    else if (!a.empty() && a[0] != '-' && r.flight.empty())
      r.flight = a;
    else
      throw std::invalid_argument("unknown argument '" + a + "' (see --help)");
  }
  if (r.flight.empty()) throw std::invalid_argument("which flight? (see --help)");
  return r;
}

std::filesystem::path flight_path(const ReplayArgs& r) {
  if (std::filesystem::exists(r.flight)) return r.flight;
  return FlightStore(r.data).path(r.flight);  // an id: bad_id for one that cannot be
}

std::optional<Config> other_config(const ReplayArgs& r, const std::filesystem::path& flight) {
  if (r.config_file.empty()) return std::nullopt;
  const Config recorded = config_from_json(FlightReader(flight).header().config);
  return apply_config_patch(recorded, read_json_file(r.config_file));
}

nlohmann::json result_json(const ReplayResult& result) {
  nlohmann::json j = {{"identical", result.identical()},
                      {"ticks", result.ticks},
                      {"differing_ticks", result.differing_ticks},
                      {"problems", result.problems}};
  if (result.first)
    j["first"] = {{"tick", result.first->tick},
                  {"t_s", result.first->t_s},
                  {"field", result.first->field},
                  {"recorded", result.first->recorded},
                  {"replayed", result.first->replayed}};
  return j;
}

void print_text(const ReplayResult& result) {
  for (const std::string& p : result.problems) std::cerr << "semvtr replay: warning: " << p << "\n";
  if (result.identical()) {
    std::cout << "identical: " << result.ticks << " ticks replayed, every decision reproduced\n";
    return;
  }
  const ReplayDifference& d = *result.first;
  char t[32];
  std::snprintf(t, sizeof t, "%.3f", d.t_s);
  std::cout << "different: first at tick " << d.tick << " (t " << t << " s): " << d.field << " recorded " << d.recorded
            << ", replayed " << d.replayed << "\n"
            << result.differing_ticks << " of " << result.ticks << " ticks differ\n";
}

}  // namespace

int run_replay(const Args& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << kReplayHelp;
    return 0;
  }
  try {
    const ReplayArgs r = parse_replay_args(args);
    const std::filesystem::path flight = flight_path(r);
    const ReplayResult result = replay_flight(flight, other_config(r, flight));
    if (r.json)
      std::cout << result_json(result).dump(2) << "\n";
    else
      print_text(result);
    return result.identical() ? 0 : 1;
  } catch (const StoreError& e) {
    std::cerr << "semvtr replay: " << e.what() << "\n";
  } catch (const std::invalid_argument& e) {
    std::cerr << "semvtr replay: " << e.what() << "\n";
  }
  return 2;
}

}  // namespace semvtr::app
