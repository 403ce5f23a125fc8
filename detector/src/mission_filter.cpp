#include "semvtr/detector/mission_filter.hpp"

#include <nlohmann/json.hpp>

namespace semvtr {

Config with_landmark_floor(Config mission, const DetectorConfig& detector, const nlohmann::json& user_config) {
  const bool user_sets_floor = user_config.is_object() && user_config.contains("filter") &&
                               user_config["filter"].is_object() && user_config["filter"].contains("min_confidence");
  if (!user_sets_floor) mission.filter.min_confidence = landmark_floor(detector);
  return mission;
}

}  // namespace semvtr
