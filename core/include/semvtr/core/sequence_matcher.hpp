#pragma once
// SeqSLAM-like relocalization over a taught route with a temporality prior (method.md).
//
// The matcher keeps the score columns D[i][t] = S_I(keyframe i, observation t) of the last N
// observations, sparse (only keyframes that share a class with the observation can score), and
// adds one column per observation without recomputing older ones. On a route with experiences
// (Route::experiences) each cell is the best of the keyframe's taught and experience scenes. Each line through (i, now)
// with slope v keyframes per observation is scored by the mean of D along it; the best line
// gives the position (its end) and the speed (its slope). Once localized, a window around the
// prior is searched first, falling back to a global search when the local score collapses.

#include <memory>
#include <optional>
#include <vector>

#include "semvtr/core/camera_geometry.hpp"
#include "semvtr/core/config.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr {

struct MatchResult {
  bool localized = false;
  KeyframeIndex index;        // end of the best line: where the newest observation is
  double velocity = 0;        // slope of the best line, keyframes per observation
  double score = 0;           // best line score after the prior, 0..1
  double sequence_score = 0;  // the same line before the prior
  double margin = 0;          // score / best score outside the exclusion radius (inf if none)
  bool prior_applied = false;
  bool local = false;    // found by the local search around the prior
  int observations = 0;  // observations in the window (<= N)
  // Whose scene scored the newest observation best at `index`: an index into the route's
  // experiences, -1 for the teach (or when the newest observation scored nothing there).
  int experience = -1;
};

// The prior as the operator sees it: a Gaussian bump centred on `center`.
struct PriorBand {
  bool active = false;
  double center = 0, sigma = 0;
};

// The score-matrix window for the heatmap: rows are keyframes [first, first + rows), columns
// the observations oldest to newest; values row-major, 0..1. Rows may be binned (`bin`
// keyframes per row, max taken) to fit a requested size.
struct HeatmapWindow {
  int first_keyframe = 0;
  int rows = 0, cols = 0;
  int bin = 1;
  std::vector<float> values;
  std::optional<MatchResult> best;
  PriorBand prior;
};

class SequenceMatcher {
 public:
  using Config = MatcherConfig;  // its section of semvtr::Config, "matcher" in JSON

  // `lens` turns a view to a keyframe's heading (MatcherConfig::score_turned_min_deg);
  // teach_turn_m_per_rad is the turn credit in the teach's odometer readings, taken off them for
  // the teach's translation (MatcherConfig::turn_translation_gate_deg).
  SequenceMatcher(std::shared_ptr<const Route> route, MatcherConfig matcher, SimilarityConfig similarity,
                  CameraLens lens = {}, double teach_turn_m_per_rad = MissionConfig{}.odometer_turn_m_per_rad);
  ~SequenceMatcher();
  SequenceMatcher(SequenceMatcher&&) noexcept;
  SequenceMatcher& operator=(SequenceMatcher&&) noexcept;

  // Adds one observation (a filtered scene) and searches. Returns the best line, localized or
  // not; before the window has min(N, 2) observations it is never localized. With the camera's
  // heading, keyframes taught facing another way (MatcherConfig::max_heading_difference_deg)
  // score nothing for this observation. With the vehicle's odometer reading (odometer.hpp) on
  // a route taught with one, the prior is centred where the path flown since the last matches
  // puts it (MatcherConfig::prior_odometry), not where the matched velocity does. With
  // score_turned_min_deg, keyframes taught facing another way score the view turned to them.
  // translation_m: the metres it has flown, turns not counted (turn_translation_gate_deg).
  MatchResult add_observation(const Scene& scene, std::optional<double> heading_rad = {},
                              std::optional<double> odometer_m = {}, std::optional<double> translation_m = {});
  // Forgets observations and the prior (e.g. after a kidnap is detected or a new repeat).
  void reset();

  std::optional<MatchResult> last() const;
  PriorBand prior() const;
  // Where the newest observation is by the path flown since the recent matches (a fractional
  // keyframe), with the odometer on a route taught with one (MatcherConfig::prior_odometry).
  std::optional<double> along_track() const;
  // Keyframe k, or the last keyframe at most max_ahead_m of taught path ahead of along_track()
  // when k lies farther ahead: look-alike views ahead must not steer the drone round a corner it
  // has not reached. k itself without the odometer.
  KeyframeIndex held_to_path(KeyframeIndex k, double max_ahead_m) const;
  // Keyframe k, or the last keyframe before the first past along_track() at which the taught
  // heading has turned more than max_turn_deg from its heading at along_track(), when k lies past
  // it: a drone yawing at a corner's start sees the turn's views, taught farther on. k itself
  // without the odometer.
  KeyframeIndex held_before_turn(KeyframeIndex k, double max_turn_deg) const;
  // Keyframe k, or, when k lies past where the taught path turns more than
  // turn_translation_gate_deg from the last fix on a straight leg, the last keyframe the
  // translation flown since that fix reaches (not before the turn): the turn's keyframes are
  // reached by flying there, not by yawing. k itself with the gate off or without a straight fix.
  KeyframeIndex held_in_turn(KeyframeIndex k) const;
  // The matrix window around the last match (or the whole route if not localized), binned to
  // at most `max_rows` rows.
  HeatmapWindow heatmap(int max_rows = 120) const;
  const Route& route() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The authors' method done the obvious way: every keyframe scored for every observation in the
// window, every line summed. The baseline for benchmarks and the reference for tests.
MatchResult brute_force_match(const Route& route, const std::vector<Scene>& window, const MatcherConfig& matcher,
                              const SimilarityConfig& similarity, const PriorBand& prior = {});

}  // namespace semvtr
