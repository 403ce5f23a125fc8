#include "semvtr/core/flicker_filter.hpp"

#include <algorithm>
#include <bit>

namespace semvtr {

FlickerFilter::FlickerFilter(FlickerConfig config) : config_(config) {}

// The best-overlapping track of the same class not yet taken this frame (-1: none).
int FlickerFilter::match(const Detection& d, const std::vector<bool>& taken) const {
  int best = -1;
  float best_iou = config_.min_overlap;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    if (taken[i] || tracks_[i].last.class_id != d.class_id) continue;
    const float iou = grown_iou(d.box, tracks_[i].last.box, config_.grow);
    if (iou >= best_iou) best_iou = iou, best = static_cast<int>(i);
  }
  return best;
}

Scene FlickerFilter::update(const Scene& now) {
  if (config_.frames <= 1) return now;
  const unsigned window = (1u << std::min(config_.frames, 31)) - 1;
  for (auto& t : tracks_) t.seen = (t.seen << 1) & window;
  std::vector<bool> taken(tracks_.size(), false);
  std::vector<Track> born;
  for (const auto& d : now.objects) {
    const int i = match(d, taken);
    if (i < 0) {
      born.push_back({d, 1u});
      continue;
    }
    taken[static_cast<std::size_t>(i)] = true;
    tracks_[static_cast<std::size_t>(i)].last = d;
    tracks_[static_cast<std::size_t>(i)].seen |= 1u;
  }
  std::erase_if(tracks_, [](const Track& t) { return t.seen == 0; });
  tracks_.insert(tracks_.end(), born.begin(), born.end());
  Scene out;
  for (const auto& t : tracks_)
    if (std::popcount(t.seen) >= config_.min_seen) out.objects.push_back(t.last);
  return out;
}

}  // namespace semvtr
