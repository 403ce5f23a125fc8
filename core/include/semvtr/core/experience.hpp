#pragma once
// Multi-experience repeat: a finished repeat kept as an experience of its route (issue 20).
//
// The repeat's own matches align it: each taught keyframe gets the scene of the observation
// the matcher placed there (the middle one in time when it placed several), so the experience
// is what the place looked like on that repeat, keyframe by keyframe; aligned to the teach, each
// observation first moves to the taught keyframe near its match that it resembles best. The sequence matcher then
// scores each keyframe by its best scene of the teach and the route's experiences
// (Route::experiences; MatchResult::experience says whose). The funnel lane reads the taught
// keyframes, the lateral estimate the followed experience's where they give none.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "semvtr/core/config.hpp"
#include "semvtr/core/mission.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr {

class ExperienceRecorder {
 public:
  // For a route of `keyframes` keyframes carrying `experiences` experiences.
  explicit ExperienceRecorder(std::size_t keyframes, std::size_t experiences = 0);
  // One repeat step: a new localized observation is kept at its matched keyframe, and its
  // match counted as a win for the scene that scored it. heading_rad: the vehicle's, then.
  void observe(double t_s, const RepeatStep& step, std::optional<double> heading_rad = {});
  // The same, by hand: the scene observed at t_s was matched at keyframe `matched`.
  void add(KeyframeIndex matched, const Scene& scene, double t_s, std::optional<double> heading_rad = {});

  // Keyframes with at least one observation.
  std::size_t matched() const;
  // One keyframe per taught keyframe: the middle observation placed there, else empty.
  Experience experience() const;
  // The same aligned to the teach's geometry, so that the next repeat's matches by it place the
  // drone where the teach would, not where this repeat's matcher did (offsets would add up
  // day after day): each observation is re-placed at the taught keyframe within `radius` of its
  // match that it scores best against (the teach alone; its match when the teach scores none
  // there), and with `shift` its boxes are moved by the median shift of the objects it shares
  // with that keyframe. radius 0: experience().
  Experience experience(const Route& teach, const SimilarityConfig& similarity, int radius, bool shift) const;
  // wins()[e]: localized observations matched best by the route's experience e.
  const std::vector<std::int64_t>& wins() const { return wins_; }

 private:
  std::vector<std::vector<Keyframe>> placed_;  // per taught keyframe, in time order
  std::vector<std::int64_t> wins_;
};

}  // namespace semvtr
