#include "semvtr/storage/flight_replay.hpp"

#include <memory>

#include "semvtr/core/mission.hpp"
#include "semvtr/storage/flight_store.hpp"

namespace semvtr {
namespace {

std::optional<ReplayDifference> compare(const FlightTick& recorded, const Mission::Step& replayed) {
  const auto a = decision_fields(recorded.step), b = decision_fields(replayed);
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const bool same = i < a.size() && i < b.size() && a[i] == b[i];
    if (same) continue;
    const auto& named = i < a.size() ? a[i] : b[i];
    return ReplayDifference{recorded.index, recorded.t_s, named.first, i < a.size() ? a[i].second : "(absent)",
                            i < b.size() ? b[i].second : "(absent)"};
  }
  return std::nullopt;
}

Mission start(const FlightReader& reader, const Config& config) {
  Mission mission(config);
  if (reader.header().kind == FlightKind::teach)
    mission.start_teach(reader.header().route_name, reader.header().camera);
  else
    mission.start_repeat(std::make_shared<const Route>(reader.route()), config);
  return mission;
}

}  // namespace

ReplayResult replay_flight(const std::filesystem::path& file, const std::optional<Config>& config) {
  FlightReader reader(file);
  Mission mission = start(reader, config ? *config : config_from_json(reader.header().config));
  ReplayResult result;
  while (const std::optional<FlightTick> tick = reader.next_tick()) {
    const Mission::Step step = mission.observe(tick->t_s, tick->detections, tick->vehicle);
    ++result.ticks;
    const std::optional<ReplayDifference> difference = compare(*tick, step);
    if (!difference) continue;
    ++result.differing_ticks;
    if (!result.first) result.first = difference;
  }
  result.problems = reader.problems();
  return result;
}

}  // namespace semvtr
