// The end by the path flown where the end zone has gone blind (MissionConfig::end_blind_max_m): the
// objects that marked the end were taken away since the teach, so no size can say the end is
// reached; the drone flies on from the last match it made on the path near the end and stops where
// its own path flown has covered the taught path from that match.

#include <cmath>

#include "semvtr/core/mission.hpp"

namespace semvtr {

std::vector<double> taught_path_to_end(const Route& route, double turn_m_per_rad) {
  std::vector<double> to_end = taught_translation(route, turn_m_per_rad);
  if (to_end.empty()) return {};
  const double end = to_end.back();
  for (double& d : to_end) d = end - d;
  return to_end;
}

// A localized view that matched objects on the path, facing the end's way, at most end_blind_max_m
// short of the end, is a fix the drone flies on from; a match farther back or facing away drops
// it, and so does a view whose objects are not localized; a view of nothing keeps it.
void Repeater::note_blind_end(double t_s, const MatchResult& match, const Scene& scene, const VehicleState& vehicle,
                              bool end_sized) {
  if (to_end_m_.empty()) return;
  unsized_views_ = end_sized ? 0 : unsized_views_ + 1;
  const auto flown = flown_.path_m();
  // Objects in view that the matcher cannot place: the drone is lost, not blind, and searches.
  if (!match.localized && !scene.objects.empty()) blind_fix_.reset();
  if (!match.localized || scene.objects.empty() || !flown) return;
  const auto i = static_cast<std::size_t>(match.index.value);
  const int last = static_cast<int>(route_->size()) - 1;
  const bool far = i >= to_end_m_.size() || to_end_m_[i] > config_.mission.end_blind_max_m;
  if (far) end_seen_ = false;  // a new approach
  end_seen_ = end_seen_ || end_sized;
  if (far || !facing_as_taught(KeyframeIndex{last}, vehicle.heading_rad) || beside_the_path()) {
    blind_fix_.reset();
    return;
  }
  // The match stays at the route's last keyframes while a drone flies on past them: the fix that
  // puts the end nearest along the path flown stands.
  const BlindEndFix fix{t_s, *flown, to_end_m_[i]};
  if (!blind_fix_ || fix.flown_m + fix.to_end_m < blind_fix_->flown_m + blind_fix_->to_end_m) blind_fix_ = fix;
}

// The path flown from the fix covers the taught path from it, the end's objects unseen on this
// approach and for at least as many observations as an end takes to confirm, facing the end's way
// and not beside the path. Where they were seen their size decides, as without this rule.
bool Repeater::blind_end_reached(const VehicleState& vehicle) const {
  const auto flown = flown_.path_m();
  if (!blind_fix_ || end_seen_ || !flown || unsized_views_ < config_.mission.end_confirm_frames) return false;
  const int last = static_cast<int>(route_->size()) - 1;
  return *flown - blind_fix_->flown_m >= blind_fix_->to_end_m &&
         facing_as_taught(KeyframeIndex{last}, vehicle.heading_rad) && !beside_the_path();
}

// Short of the end by the path flown since the fix, and within twice the time the rest takes at the
// controller's speed: follow the route on (the lane and the heading taught ahead) instead of searching.
bool Repeater::flying_blind_to_end(double t_s) const {
  const auto flown = flown_.path_m();
  if (!blind_fix_ || end_seen_ || !flown || *flown - blind_fix_->flown_m >= blind_fix_->to_end_m) return false;
  const double speed = std::max(1e-3, config_.controller.forward_speed);
  return t_s - blind_fix_->t_s <= config_.mission.lost_timeout_s + 2.0 * blind_fix_->to_end_m / speed;
}

}  // namespace semvtr
