#include "semvtr/storage/flight_changes.hpp"

#include <stdexcept>

#include "semvtr/core/config.hpp"
#include "semvtr/core/similarity.hpp"
#include "semvtr/storage/flight_store.hpp"

namespace semvtr {

FlightChanges flight_changes(const std::filesystem::path& file, const ChangeReport::Config& config) {
  FlightReader reader(file);
  if (reader.header().kind != FlightKind::repeat)
    throw StoreError(StoreError::Kind::corrupt,
                     file.filename().string() + " is a teach: a change report needs a repeat");
  FlightChanges out;
  out.route = reader.route();
  FilterConfig filter;
  try {
    filter = config_from_json(reader.header().config).filter;
  } catch (const std::invalid_argument& e) {  // JsonError: a key the configuration refuses
    throw StoreError(StoreError::Kind::corrupt, file.filename().string() + ": its recorded configuration: " + e.what());
  }
  while (const std::optional<FlightTick> tick = reader.next_tick()) {
    const std::optional<RepeatStep>& r = tick->step.repeat;
    if (!r || !r->observation || !r->match || !r->match->localized) continue;
    out.ticks.push_back({tick->t_s, r->match->index, filter_detections(tick->detections, filter).objects,
                         tick->vehicle.altitude_m, tick->vehicle.heading_rad});
  }
  out.problems = reader.problems();
  out.report = change_report(out.route, out.ticks, config);
  return out;
}

FlightsHistory flights_history(const std::vector<std::filesystem::path>& files, const ChangeReport::Config& config,
                               const ChangeHistory::Config& history) {
  FlightsHistory out;
  std::vector<ChangeReport> reports;
  for (const std::filesystem::path& f : files) {
    try {
      FlightChanges c = flight_changes(f, config);
      if (!out.flights.empty() && !(c.route.keyframes == out.flights.front().route.keyframes)) {
        out.skipped.push_back({f, "repeats another route than " + out.files.front().filename().string()});
        continue;
      }
      reports.push_back(c.report);
      out.files.push_back(f);
      out.flights.push_back(std::move(c));
    } catch (const StoreError& e) {
      out.skipped.push_back({f, e.what()});
    }
  }
  out.history = change_history(out.flights.empty() ? Route{} : out.flights.front().route, reports, config, history);
  return out;
}

}  // namespace semvtr
