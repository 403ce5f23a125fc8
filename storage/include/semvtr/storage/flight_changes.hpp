#pragma once
// The change report of recorded repeats (change_report.hpp) read from their flight files: the
// route each flight carries, and the ticks whose match was fresh and localized, with their
// detections filtered as the recorded configuration's matcher saw them.

#include <filesystem>
#include <string>
#include <vector>

#include "semvtr/core/change_report.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr {

struct FlightChanges {
  Route route;                    // the repeated route, as the flight recorded it
  std::vector<ChangeTick> ticks;  // localized, fresh-match ticks
  ChangeReport report;
  std::vector<std::string> problems;  // damaged records the reader skipped, a torn tail
};

// Throws StoreError: not_found, io, corrupt (not a flight, damaged header or route), and
// corrupt too for a teach flight ("... is a teach: a change report needs a repeat").
FlightChanges flight_changes(const std::filesystem::path& file, const ChangeReport::Config& config = {});

// The history of several repeats of one route, the route of the first readable one. A flight
// that cannot be read (any StoreError) or repeats another route (other keyframes) is skipped,
// with the reason: one damaged flight does not hide the others.
struct FlightsHistory {
  struct Skipped {
    std::filesystem::path file;
    std::string reason;
  };
  std::vector<std::filesystem::path> files;  // of `flights`, in order
  std::vector<FlightChanges> flights;
  std::vector<Skipped> skipped;
  ChangeHistory history;
};
FlightsHistory flights_history(const std::vector<std::filesystem::path>& files, const ChangeReport::Config& config = {},
                               const ChangeHistory::Config& history = {});

}  // namespace semvtr
