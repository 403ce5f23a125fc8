#pragma once
// What the mission runner's sources share (mission_runner.cpp: the step; mission_orders.cpp:
// the orders; teach_recording.cpp: the route being written): its internal records and the
// mission's state tests.

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "detail/route_recorder.hpp"
#include "semvtr/server/mission_runner.hpp"

namespace semvtr::server {

struct MissionRunner::Pending {
  enum class Kind { teach, repeat } kind;
  std::string name;
  std::shared_ptr<const Route> route;
  Config config;
  Clock::time_point since;
};

struct MissionRunner::Closing {
  std::shared_ptr<detail::RouteRecorder> recorder;
  RouteManifest route;  // as known when it was closed
  std::string why;      // for the log
  std::vector<BlindStretch> blind;
};

namespace detail {

inline bool is_active(MissionState s) {
  return s == MissionState::teaching || s == MissionState::relocalizing || s == MissionState::repeating;
}

// The vehicle reports a low battery (the Bebop link adds "low_battery" for every battery alert).
inline bool battery_low(const Telemetry& t) {
  return std::find(t.alerts.begin(), t.alerts.end(), "low_battery") != t.alerts.end();
}
inline bool airborne(const Telemetry& t) {
  return t.flying_state == FlyingState::hovering || t.flying_state == FlyingState::flying;
}

}  // namespace detail
}  // namespace semvtr::server
