#include "detail/experience_index.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace semvtr::detail {

ExperienceIndex::ExperienceIndex(const Route& route, SimilarityConfig similarity, double floor)
    : taught_(route, similarity, floor) {
  if (route.experiences.size() > 32000) throw std::invalid_argument("a route can hold at most 32000 experiences");
  for (const Experience& e : route.experiences) {
    if (e.keyframes.size() != route.keyframes.size())
      throw std::invalid_argument("experience \"" + e.id + "\" has " + std::to_string(e.keyframes.size()) +
                                  " keyframes, its route " + std::to_string(route.keyframes.size()));
    auto layer = std::make_unique<Route>();
    layer->camera = route.camera;
    layer->keyframes = e.keyframes;
    experiences_.emplace_back(*layer, similarity, floor);
    layers_.push_back(std::move(layer));
  }
}

SparseColumn ExperienceIndex::score(const Scene& scene, int lo, int hi, std::optional<double> heading_rad,
                                    double max_heading_difference_deg) const {
  SparseColumn out = taught_.score(scene, lo, hi, heading_rad, max_heading_difference_deg);
  if (experiences_.empty() || out.lo >= out.hi) return out;
  const auto n = static_cast<std::size_t>(out.hi - out.lo);
  best_.assign(n, 0.0f);
  from_.assign(n, 0);
  for (std::size_t j = 0; j < out.index.size(); ++j)
    best_[static_cast<std::size_t>(out.index[j] - out.lo)] = out.score[j];
  for (std::size_t e = 0; e < experiences_.size(); ++e) {
    const SparseColumn col = experiences_[e].score(scene, lo, hi, heading_rad, max_heading_difference_deg);
    for (std::size_t j = 0; j < col.index.size(); ++j) {
      const auto at = static_cast<std::size_t>(col.index[j] - out.lo);
      if (col.score[j] > best_[at]) best_[at] = col.score[j], from_[at] = static_cast<std::int16_t>(e + 1);
    }
  }
  out.index.clear(), out.score.clear();
  for (std::size_t at = 0; at < n; ++at) {
    if (best_[at] <= 0) continue;
    out.index.push_back(out.lo + static_cast<std::int32_t>(at));
    out.score.push_back(best_[at]);
    out.source.push_back(from_[at]);
  }
  return out;
}

}  // namespace semvtr::detail
