#pragma once
// The change report against the truth of a simulated world: which world object each taught
// object is (its boxes against the teach world's true views from the keyframes' poses), and what
// the repeat world did to it (moved, removed). Precision and recall of the report's "displaced"
// and "missing" against "moved" and "removed".

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "semvtr/core/change_report.hpp"
#include "semvtr/drone/world.hpp"

namespace semvtr::app {

enum class TrueChange { unchanged, moved, removed };

// Per object id of `teach`: what `repeat` did to it (moved: position or yaw changed by more than
// 1 cm or 1 degree; removed: no object of that id).
std::map<std::string, TrueChange> true_changes(const World& teach, const World& repeat);

// The world object (id) each taught object of `route` is, "" when none fits: the one of its class
// whose true box from the keyframes' poses overlaps its boxes best, mean IoU at least min_iou.
std::vector<std::string> identify_objects(const Route& route, const World& teach, const ChangeReport::Config& config,
                                          double min_iou = 0.3);

// Counts over repeats, per world object viewed (a taught object of it not "not_viewed"): its
// verdict is the one of its taught objects' with the most expected ticks.
struct ChangeScore {
  int tp = 0, fp = 0, fn = 0;
  double precision() const { return tp + fp ? double(tp) / (tp + fp) : 1.0; }
  double recall() const { return tp + fn ? double(tp) / (tp + fn) : 1.0; }
};
struct ChangeTruthScore {
  ChangeScore moved;                    // report "displaced" against truth "moved"
  ChangeScore removed;                  // report "missing" against truth "removed"
  ChangeScore changed;                  // report "displaced" or "missing" against truth "moved" or "removed"
  ChangeScore flagged;                  // the history's flagged objects against truth "removed"
  int repeats = 0, viewed = 0;          // world objects viewed, summed over repeats
  int new_objects = 0;                  // reported, summed over repeats (the moved world adds none)
  std::vector<nlohmann::json> objects;  // per repeat and world object: truth and verdict
};
ChangeTruthScore score_changes(const std::vector<ChangeReport>& reports, const ChangeHistory& history,
                               const std::vector<std::string>& identity,
                               const std::map<std::string, TrueChange>& truth);
nlohmann::json to_json(const ChangeTruthScore& score);

}  // namespace semvtr::app
