#pragma once
// The mission's detection filter while a real detector runs: its confidence floor is the
// detector's (landmark_floor()), as every model scores on a scale of its own.

#include <nlohmann/json_fwd.hpp>

#include "semvtr/core/config.hpp"
#include "semvtr/detector/detector.hpp"

namespace semvtr {

// `mission` with filter.min_confidence = landmark_floor(detector), unless `user_config` (the
// user's configuration JSON as --config gives it; null: none) sets filter.min_confidence itself.
Config with_landmark_floor(Config mission, const DetectorConfig& detector, const nlohmann::json& user_config);

}  // namespace semvtr
