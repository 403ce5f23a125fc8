#pragma once
// The matcher's cells over a route with experiences: each keyframe scores an observation by
// its best scene of the teach and the experiences aligned to it (Route::experiences), and the
// column says which one that was. Without experiences it is the teach's SceneIndex, unchanged.
//
// The teach and the experiences are the layers of one SceneIndex (layer 0 the teach, e + 1
// experience e), each with its own postings: one call scores an observation against any ranges
// of any layers, prepared once, and reads nothing of the layers it does not score.

#include <optional>
#include <utility>
#include <vector>

#include "detail/scene_index.hpp"
#include "semvtr/core/config.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr::detail {

// Which experiences a column reads where. Default: every experience everywhere; else the
// followed ones over the whole range, the probed ones only over keyframes [probe_lo, probe_hi),
// the others nowhere. Lists of experience indices (Route::experiences), so that a column costs
// what the few it reads cost, not a flag per experience.
struct ExperienceSelection {
  bool every = true;
  std::vector<int> followed;
  std::vector<int> probed;  // none of them followed
  int probe_lo = 0, probe_hi = 0;
  bool all() const { return every; }
};

class ExperienceIndex {
 public:
  // `route` must outlive the index. Throws std::invalid_argument for an experience that has
  // not as many keyframes as the route.
  ExperienceIndex(const Route& route, SimilarityConfig similarity, double floor);
  // As SceneIndex::score, each cell the maximum over the teach and the experiences selected
  // there (the teach on a tie, then the first experience), SparseColumn::source saying whose;
  // each scene's own heading gates it. probe_best, when given, receives per experience its own
  // best cell in [probe_lo, probe_hi) (every experience's with the default selection), -1 for
  // one not scored there.
  SparseColumn score(const Scene& scene, int lo, int hi, std::optional<double> heading_rad,
                     double max_heading_difference_deg, const ExperienceSelection& selection = {},
                     std::vector<float>* probe_best = nullptr) const;
  int size() const { return keyframes_; }
  int experiences() const { return layers_ - 1; }

 private:
  void chosen(const ExperienceSelection& selection) const;  // into chosen_

  int keyframes_ = 0;
  int layers_ = 1;  // the teach and each experience
  SceneIndex index_;
  mutable std::vector<std::pair<int, int>> ranges_;   // scratch, as the cells below
  mutable SparseColumn all_;                          // every range's cells, layer after layer
  mutable std::vector<std::pair<int, bool>> chosen_;  // (experience, followed) in layer order
  mutable std::vector<float> best_;                   // the merged cells of [lo, hi)
  mutable std::vector<std::int16_t> from_;
};

}  // namespace semvtr::detail
