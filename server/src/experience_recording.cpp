// The mission runner's experiences: a repeat recorded as an experience of its route by its own
// matches; at its end the use of the experiences it loaded is counted (and the store prunes by
// its rule) and, when the operator asked for it (`"keep_experience": true`) and the repeat
// finished, the new one is kept. The disk work is a few small atomic files at the end, as the
// flight recording's; a failing disk is told to the operator and the mission is unaffected.

#include "detail/mission_runner_parts.hpp"
#include "semvtr/server/mission_runner.hpp"

namespace semvtr::server {

void MissionRunner::record_experience_locked(const Frame& frame, const VehicleState& vehicle,
                                             const Mission::Step& step) {
  if (experience_ && step.repeat) experience_->observe(frame.timestamp_s, *step.repeat, vehicle.heading_rad);
}

void MissionRunner::end_experience_locked() {
  if (!experience_ || detail::is_active(mission_.state()) || !route_) return;
  ExperienceRecorder recorder = std::move(*experience_);
  experience_.reset();
  const std::string& id = route_->id;
  const Repeater* repeat = mission_.repeater();
  const auto experience = [&] {
    if (!repeat) return recorder.experience();
    const MatcherConfig& m = repeat->config().matcher;
    return recorder.experience(repeat->route(), repeat->config().similarity, m.experience_align_radius,
                               m.experience_align_shift);
  };
  try {
    if (!experience_ids_.empty()) {
      std::vector<std::pair<std::string, std::int64_t>> wins;
      for (std::size_t e = 0; e < experience_ids_.size() && e < recorder.wins().size(); ++e)
        wins.emplace_back(experience_ids_[e], recorder.wins()[e]);
      store_.record_experience_use(id, experience_ids_, wins);
      // The store's rule (ExperiencePruning): idle for 5 repeats without a win, or past 10.
      for (const std::string& gone : store_.prune_experiences(id))
        log("info", "pruned experience " + gone + " of route " + id + " (never matched best, or the oldest past 10)");
    }
    if (mission_.state() == MissionState::finished && !keep_experience_) finished_experience_ = experience();
    if (keep_experience_ && mission_.state() == MissionState::finished) {
      const ExperienceInfo kept = store_.keep_experience(id, experience(), experience_conditions());
      log("info", "kept the repeat as experience " + kept.id + " of route " + id + " (" +
                      std::to_string(kept.matched_keyframes) + " of " + std::to_string(kept.keyframe_count) +
                      " keyframes matched)");
    }
  } catch (const StoreError& e) {
    log("warn", std::string("the repeat's experience was not stored: ") + e.what());
  } catch (const std::invalid_argument& e) {
    log("warn", std::string("the repeat's experience was not stored: ") + e.what());
  }
}

nlohmann::json MissionRunner::experience_conditions() const {
  nlohmann::json conditions = {{"source", "repeat"}, {"vehicle", description_}};
  if (!config_.world_name.empty()) conditions["world"] = config_.world_name;
  return conditions;
}

ExperienceInfo MissionRunner::keep_last_repeat(const std::string& route_id) {
  Experience experience;
  nlohmann::json conditions;
  {
    std::lock_guard lock(mutex_);
    if (!finished_experience_ || !route_ || route_->id != route_id || mission_.state() != MissionState::finished)
      throw MissionError(MissionError::Kind::conflict,
                         "no finished repeat of route " + route_id + " to keep (or it was kept already)");
    experience = std::move(*finished_experience_);
    finished_experience_.reset();
    conditions = experience_conditions();
  }
  // The files outside the lock; a store that fails keeps the repeat for another try.
  try {
    const ExperienceInfo kept = store_.keep_experience(route_id, experience, conditions);
    std::lock_guard lock(mutex_);
    log("info", "kept the repeat as experience " + kept.id + " of route " + route_id + " (" +
                    std::to_string(kept.matched_keyframes) + " of " + std::to_string(kept.keyframe_count) +
                    " keyframes matched)");
    return kept;
  } catch (...) {
    std::lock_guard lock(mutex_);
    if (!finished_experience_ && route_ && route_->id == route_id && mission_.state() == MissionState::finished)
      finished_experience_ = std::move(experience);
    throw;
  }
}

}  // namespace semvtr::server
