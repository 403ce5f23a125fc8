#include "semvtr/core/label_vote.hpp"

#include <algorithm>
#include <cmath>

namespace semvtr {

LabelVote::LabelVote(LabelVoteConfig config)
    : config_(config), decay_(config.frames > 0 ? std::pow(0.5, 1.0 / config.frames) : 1.0) {}

void LabelVote::add_vote(Track& track, const Detection& d) const {
  for (Vote& v : track.votes) v.weight *= decay_;
  const auto it =
      std::find_if(track.votes.begin(), track.votes.end(), [&](const Vote& v) { return v.class_id == d.class_id; });
  if (it != track.votes.end())
    it->weight += d.confidence;
  else
    track.votes.push_back({d.class_id, d.class_name, d.confidence});
}

// Ties go to the name voted for first: a new name must outweigh the old one to take over.
const LabelVote::Vote& LabelVote::leader(const Track& track) {
  return *std::max_element(track.votes.begin(), track.votes.end(),
                           [](const Vote& a, const Vote& b) { return a.weight < b.weight; });
}

Scene LabelVote::update(Scene now) {
  if (config_.frames <= 0) return now;
  // Pairs of (detection, track) by overlap, best first, each side taken once: across names.
  struct Pair {
    float iou;
    std::size_t detection, track;
  };
  std::vector<Pair> pairs;
  for (std::size_t d = 0; d < now.objects.size(); ++d)
    for (std::size_t t = 0; t < tracks_.size(); ++t)
      if (const float iou = grown_iou(now.objects[d].box, tracks_[t].box, config_.grow); iou >= config_.min_overlap)
        pairs.push_back({iou, d, t});
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.iou > b.iou; });
  std::vector<int> track_of(now.objects.size(), -1);
  std::vector<bool> taken(tracks_.size(), false);
  for (const Pair& p : pairs)
    if (track_of[p.detection] < 0 && !taken[p.track]) {
      track_of[p.detection] = static_cast<int>(p.track);
      taken[p.track] = true;
    }
  for (std::size_t t = 0; t < tracks_.size(); ++t) tracks_[t].missed = taken[t] ? 0 : tracks_[t].missed + 1;
  for (std::size_t d = 0; d < now.objects.size(); ++d) {
    Detection& seen = now.objects[d];
    if (track_of[d] < 0) {
      track_of[d] = static_cast<int>(tracks_.size());
      tracks_.push_back({seen.box, {}, 0});
    }
    Track& track = tracks_[static_cast<std::size_t>(track_of[d])];
    track.box = seen.box;
    add_vote(track, seen);
    const Vote& lead = leader(track);
    seen.class_id = lead.class_id;
    seen.class_name = lead.class_name;
  }
  std::erase_if(tracks_, [&](const Track& t) { return t.missed > config_.max_missed; });
  return now;
}

}  // namespace semvtr
