#pragma once
// Deterministic replay: the recorded inputs of a flight fed to a new Mission, each decision
// compared with the recorded one (decision_fields, exact to the last bit). Under the recorded
// configuration every decision must come back the same; under another, the first difference
// shows where a tuning change would have flown differently.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "semvtr/core/config.hpp"

namespace semvtr {

struct ReplayDifference {
  std::int64_t tick = 0;  // index as recorded
  double t_s = 0;
  std::string field;  // as decision_fields names it: "command.forward", "match.index", ...
  std::string recorded, replayed;
};

struct ReplayResult {
  std::int64_t ticks = 0;            // replayed
  std::int64_t differing_ticks = 0;  // with at least one field different
  std::optional<ReplayDifference> first;
  std::vector<std::string> problems;  // records the reader skipped: the replay past them is not exact
  bool identical() const { return !first; }
};

// Replays the flight at `file` under its recorded configuration, or `config` when given.
// Throws StoreError (not_found, io, corrupt) for a flight that cannot be read and
// std::invalid_argument when its recorded configuration does not parse.
ReplayResult replay_flight(const std::filesystem::path& file, const std::optional<Config>& config = std::nullopt);

}  // namespace semvtr
