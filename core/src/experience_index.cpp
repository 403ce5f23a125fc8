#include "detail/experience_index.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace semvtr::detail {

namespace {

// The route's keyframes, then each experience's, as the index's layers.
std::vector<std::span<const Keyframe>> layers(const Route& route) {
  if (route.experiences.size() > 32000) throw std::invalid_argument("a route can hold at most 32000 experiences");
  if (route.keyframes.size() * (route.experiences.size() + 1) > 2'000'000'000)
    throw std::invalid_argument("a route and its experiences can hold at most 2e9 keyframes");
  std::vector<std::span<const Keyframe>> out{route.keyframes};
  for (const Experience& e : route.experiences) {
    if (e.keyframes.size() != route.keyframes.size())
      throw std::invalid_argument("experience \"" + e.id + "\" has " + std::to_string(e.keyframes.size()) +
                                  " keyframes, its route " + std::to_string(route.keyframes.size()));
    out.emplace_back(e.keyframes);
  }
  return out;
}

}  // namespace

ExperienceIndex::ExperienceIndex(const Route& route, SimilarityConfig similarity, double floor)
    : keyframes_(static_cast<int>(route.size())),
      layers_(static_cast<int>(route.experiences.size()) + 1),
      index_(layers(route), similarity, floor) {}

// The experiences `selection` reads, each once (followed wins over probed), in layer order.
void ExperienceIndex::chosen(const ExperienceSelection& selection) const {
  chosen_.clear();
  if (selection.all()) {
    for (int e = 0; e + 1 < layers_; ++e) chosen_.emplace_back(e, true);
    return;
  }
  for (int e : selection.followed) chosen_.emplace_back(e, true);
  for (int e : selection.probed) chosen_.emplace_back(e, false);
  std::erase_if(chosen_, [&](const auto& c) { return c.first < 0 || c.first + 1 >= layers_; });
  std::sort(chosen_.begin(), chosen_.end(),
            [](const auto& a, const auto& b) { return a.first != b.first ? a.first < b.first : a.second > b.second; });
  chosen_.erase(
      std::unique(chosen_.begin(), chosen_.end(), [](const auto& a, const auto& b) { return a.first == b.first; }),
      chosen_.end());
}

SparseColumn ExperienceIndex::score(const Scene& scene, int lo, int hi, std::optional<double> heading_rad,
                                    double max_heading_difference_deg, const ExperienceSelection& selection,
                                    std::vector<float>* probe_best) const {
  if (layers_ == 1) return index_.score(scene, lo, hi, heading_rad, max_heading_difference_deg);
  lo = std::max(lo, 0), hi = std::min(hi, keyframes_);
  SparseColumn out;
  out.lo = lo, out.hi = hi;
  const int probe_lo = std::max(lo, selection.probe_lo), probe_hi = std::min(hi, selection.probe_hi);
  if (probe_best) probe_best->assign(static_cast<std::size_t>(layers_ - 1), -1.0f);
  if (lo >= hi) return out;
  chosen(selection);
  ranges_.assign(1, {lo, hi});
  for (const auto& [e, everywhere] : chosen_) {
    const int base = (e + 1) * keyframes_;
    if (everywhere)
      ranges_.emplace_back(base + lo, base + hi);
    else if (probe_lo < probe_hi)
      ranges_.emplace_back(base + probe_lo, base + probe_hi);
    if (probe_best && probe_lo < probe_hi) (*probe_best)[static_cast<std::size_t>(e)] = 0.0f;
  }
  index_.score(scene, ranges_, heading_rad, max_heading_difference_deg, all_);
  const SparseColumn& all = all_;
  // Cells come layer after layer, teach first: a later layer takes a cell only by beating it.
  const auto n = static_cast<std::size_t>(hi - lo);
  best_.assign(n, 0.0f);
  from_.assign(n, 0);
  for (std::size_t j = 0; j < all.index.size(); ++j) {
    const int layer = all.index[j] / keyframes_;
    const int k = all.index[j] - layer * keyframes_;
    const auto at = static_cast<std::size_t>(k - lo);
    if (all.score[j] > best_[at]) best_[at] = all.score[j], from_[at] = static_cast<std::int16_t>(layer);
    if (probe_best && layer > 0 && k >= probe_lo && k < probe_hi) {
      float& b = (*probe_best)[static_cast<std::size_t>(layer - 1)];
      b = std::max(b, all.score[j]);
    }
  }
  // The window keeps the column: one allocation per vector, not a doubling series.
  const auto cells = static_cast<std::size_t>(std::count_if(best_.begin(), best_.end(), [](float b) { return b > 0; }));
  out.index.reserve(cells), out.score.reserve(cells), out.source.reserve(cells);
  for (std::size_t at = 0; at < n; ++at) {
    if (best_[at] <= 0) continue;
    out.index.push_back(lo + static_cast<std::int32_t>(at));
    out.score.push_back(best_[at]);
    out.source.push_back(from_[at]);
  }
  return out;
}

}  // namespace semvtr::detail
