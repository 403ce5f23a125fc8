#pragma once
// The matcher's cells over a route with experiences: each keyframe scores an observation by
// its best scene of the teach and the experiences aligned to it (Route::experiences), and the
// column says which one that was. Without experiences it is the teach's SceneIndex, unchanged.

#include <memory>
#include <optional>
#include <vector>

#include "detail/scene_index.hpp"
#include "semvtr/core/config.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr::detail {

class ExperienceIndex {
 public:
  // `route` must outlive the index. Throws std::invalid_argument for an experience that has
  // not as many keyframes as the route.
  ExperienceIndex(const Route& route, SimilarityConfig similarity, double floor);
  // As SceneIndex::score, each cell the maximum over the teach and the experiences (the teach on
  // a tie), SparseColumn::source saying whose; each scene's own heading gates it.
  SparseColumn score(const Scene& scene, int lo, int hi, std::optional<double> heading_rad,
                     double max_heading_difference_deg) const;
  int size() const { return taught_.size(); }

 private:
  SceneIndex taught_;
  std::vector<std::unique_ptr<const Route>> layers_;  // each experience as a route (stable addresses)
  std::vector<SceneIndex> experiences_;
  mutable std::vector<float> best_;  // scratch: the merged cells of [lo, hi)
  mutable std::vector<std::int16_t> from_;
};

}  // namespace semvtr::detail
