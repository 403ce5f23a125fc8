// semvtr flight changes FLIGHT...: the change report of recorded repeats (change_report.hpp),
// over several of one route the objects missing again and again; with --truth, scored against
// the simulated worlds the route was taught and repeated in.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "experiment/change_truth.hpp"
#include "options.hpp"
#include "semvtr/core/json_reader.hpp"
#include "semvtr/drone/world.hpp"
#include "semvtr/storage/flight_changes.hpp"
#include "semvtr/storage/flight_store.hpp"

namespace semvtr::app {
namespace {

constexpr const char* kFlightHelp =
    "usage: semvtr flight changes FLIGHT... [--data DIR] [--config FILE] [--json]\n"
    "                            [--truth TEACH_WORLD REPEAT_WORLD]\n"
    "The change report of recorded repeats: which of the route's taught objects each repeat saw\n"
    "where taught, displaced or not at all (missing), which new objects it saw, per stretch; with\n"
    "several flights of one route, the objects missing again and again and the stretches relying\n"
    "on them. FLIGHT is a .flight file, a flight id in DIR/flights/, or a folder of .flight files\n"
    "(e.g. `semvtr experiment --record DIR`'s DIR/flights). Exits 0, 2 when nothing can be read.\n\noptions:\n"
    "  --data DIR     data directory holding flights/ (default semvtr-data)\n"
    "  --config FILE  the report's thresholds (JSON, keys of `semvtr flight changes --defaults`)\n"
    "  --defaults     print the report's default thresholds and exit\n"
    "  --json         the reports (one flight) or the history (several) as JSON\n"
    "  --truth T R    simulated worlds: score the reports against what R moved and removed of T\n"
    "                 (precision and recall of displaced against moved, missing against removed)\n";

struct FlightArgs {
  std::vector<std::string> flights;
  std::string data = "semvtr-data", config_file, truth_teach, truth_repeat;
  bool json = false, defaults = false;
};

FlightArgs parse_args(const Args& args) {
  FlightArgs f;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--data")
      f.data = option_value(args, i);
    else if (a == "--config")
      f.config_file = option_value(args, i);
    else if (a == "--json")
      f.json = true;
    else if (a == "--defaults")
      f.defaults = true;
    else if (a == "--truth") {
      f.truth_teach = option_value(args, i);
      f.truth_repeat = option_value(args, i);
    } else if (!a.empty() && a[0] != '-')
      f.flights.push_back(a);
    else
      throw std::invalid_argument("unknown argument '" + a + "' (see --help)");
  }
  if (f.flights.empty() && !f.defaults) throw std::invalid_argument("which flights? (see --help)");
  return f;
}

std::vector<std::filesystem::path> flight_files(const FlightArgs& f) {
  std::vector<std::filesystem::path> out;
  for (const std::string& name : f.flights) {
    if (std::filesystem::is_directory(name)) {
      std::vector<std::filesystem::path> in;
      for (const auto& e : std::filesystem::directory_iterator(name))
        if (e.path().extension() == ".flight") in.push_back(e.path());
      std::sort(in.begin(), in.end());
      out.insert(out.end(), in.begin(), in.end());
    } else if (std::filesystem::exists(name)) {
      out.emplace_back(name);
    } else {
      out.push_back(FlightStore(f.data).path(name));  // an id: bad_id for one that cannot be
    }
  }
  return out;
}

const char* pct(double v, char* buf) {
  std::snprintf(buf, 16, "%.1f %%", 100 * v);
  return buf;
}

void print_report(const std::filesystem::path& file, const FlightChanges& c) {
  const ChangeReport& r = c.report;
  std::cout << file.stem().string() << ": " << r.ticks << " localized ticks over " << r.keyframes << " keyframes; "
            << r.objects.size() << " taught objects: " << r.count(ObjectChange::as_taught) << " as taught, "
            << r.count(ObjectChange::displaced) << " displaced, " << r.count(ObjectChange::missing) << " missing, "
            << r.count(ObjectChange::not_viewed) << " not viewed; " << r.new_objects.size() << " new\n";
  for (const TaughtObject& o : r.objects)
    if (o.change == ObjectChange::displaced || o.change == ObjectChange::missing)
      std::cout << "  " << to_string(o.change) << " " << o.class_name << " #" << o.id << " (keyframes " << o.first
                << "-" << o.last << "): seen " << o.as_taught + o.displaced << " of " << o.expected << " ticks\n";
  for (const NewObject& o : r.new_objects)
    std::cout << "  new " << o.class_name << " (keyframes " << o.first << "-" << o.last << ", " << o.ticks
              << " ticks)\n";
  for (const std::string& p : c.problems) std::cerr << "semvtr flight: warning: " << p << "\n";
}

int run_changes(const FlightArgs& f) {
  const ChangeReport::Config config = f.config_file.empty()
                                          ? ChangeReport::Config{}
                                          : change_config_from_json(read_json_file(f.config_file), f.config_file);
  const FlightsHistory h = flights_history(flight_files(f), config);
  for (const auto& s : h.skipped) std::cerr << "semvtr flight: skipped " << s.file.string() << ": " << s.reason << "\n";
  if (h.flights.empty()) {
    std::cerr << "semvtr flight: no repeat could be read\n";
    return 2;
  }
  nlohmann::json out;
  if (h.flights.size() == 1)
    out = to_json(h.flights[0].report);
  else {
    out = to_json(h.history);
    out["reports"] = nlohmann::json::array();
    for (std::size_t i = 0; i < h.flights.size(); ++i) {
      nlohmann::json one = to_json(h.flights[i].report);
      out["reports"].push_back({{"flight", h.files[i].stem().string()}, {"counts", one["counts"]}});
    }
  }
  if (!f.json) {
    for (std::size_t i = 0; i < h.flights.size(); ++i) print_report(h.files[i], h.flights[i]);
    if (h.flights.size() > 1) {
      std::cout << "over " << h.history.repeats
                << " repeats, flagged (missing again and again): " << h.history.flagged.size() << "\n";
      for (int id : h.history.flagged) {
        const ChangeHistory::Object& o = h.history.objects[id];
        std::cout << "  " << o.class_name << " #" << o.id << " (keyframes " << o.first << "-" << o.last
                  << "): missing in " << o.missing << " of " << o.viewed << " repeats; stretches relying on it:";
        for (const auto& s : o.relied_on_by)
          std::cout << " " << s.first << "-" << s.last << " (" << int(std::lround(100 * s.share)) << " %)";
        std::cout << (o.relied_on_by.empty() ? " none\n" : "\n");
      }
    }
  }
  if (!f.truth_teach.empty()) {
    const World teach = world_named(f.truth_teach), repeat = world_named(f.truth_repeat);
    const std::vector<std::string> identity = identify_objects(h.flights.front().route, teach, config);
    std::vector<ChangeReport> reports;
    for (const FlightChanges& c : h.flights) reports.push_back(c.report);
    const ChangeTruthScore s = score_changes(reports, h.history, identity, true_changes(teach, repeat));
    out["truth"] = to_json(s);
    out["truth"]["identity"] = identity;
    if (!f.json) {
      char a[16], b[16];
      std::cout << "against the worlds' truth, " << s.repeats << " repeats, " << s.viewed << " object views:\n"
                << "  moved   (displaced): precision " << pct(s.moved.precision(), a) << ", recall "
                << pct(s.moved.recall(), b) << "  (tp " << s.moved.tp << ", fp " << s.moved.fp << ", fn " << s.moved.fn
                << ")\n";
      std::cout << "  removed (missing):   precision " << pct(s.removed.precision(), a) << ", recall "
                << pct(s.removed.recall(), b) << "  (tp " << s.removed.tp << ", fp " << s.removed.fp << ", fn "
                << s.removed.fn << ")\n";
      std::cout << "  changed (either):    precision " << pct(s.changed.precision(), a) << ", recall "
                << pct(s.changed.recall(), b) << "  (tp " << s.changed.tp << ", fp " << s.changed.fp << ", fn "
                << s.changed.fn << ")\n";
      std::cout << "  flagged vs removed:  precision " << pct(s.flagged.precision(), a) << ", recall "
                << pct(s.flagged.recall(), b) << "  (tp " << s.flagged.tp << ", fp " << s.flagged.fp << ", fn "
                << s.flagged.fn << ")\n  new objects reported: " << s.new_objects << "\n";
    }
  }
  if (f.json) std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace

int run_flight(const Args& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] != "changes") {
    std::cout << kFlightHelp;
    return args.empty() || args[0] == "--help" || args[0] == "-h" ? 0 : 2;
  }
  try {
    const FlightArgs f = parse_args(args);
    if (f.defaults) {
      std::cout << to_json(ChangeReport::Config{}).dump(2) << "\n";
      return 0;
    }
    return run_changes(f);
  } catch (const StoreError& e) {
    std::cerr << "semvtr flight: " << e.what() << "\n";
  } catch (const std::invalid_argument& e) {  // bad arguments, a bad --config (JsonError), a bad world
    std::cerr << "semvtr flight: " << e.what() << "\n";
  } catch (const std::runtime_error& e) {  // a world file that cannot be read
    std::cerr << "semvtr flight: " << e.what() << "\n";
  }
  return 2;
}

}  // namespace semvtr::app
