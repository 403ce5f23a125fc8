#pragma once
// A real network names one object differently from frame to frame: a coat button is a kite in
// one frame and a surfboard in the next. The scene matcher pairs objects by name, so each flip
// loses a pair (and, between look-alikes, may pair the wrong ones). The vote follows each object
// from frame to frame by its box and reports it under the name with the most recent confidence
// behind it.

#include <string>
#include <vector>

#include "semvtr/core/config.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr {

class LabelVote {
 public:
  explicit LabelVote(LabelVoteConfig config = {});

  // The scene with each object renamed to its track's leading name (box and confidence as
  // seen). Each sighting adds its confidence to its own name's vote, after the track's votes
  // have decayed by 2^(-1/frames). frames == 0 passes the scene through.
  Scene update(Scene now);

 private:
  struct Vote {
    int class_id;
    std::string class_name;
    double weight;
  };
  struct Track {
    Box box;
    std::vector<Vote> votes;
    int missed = 0;
  };
  void add_vote(Track& track, const Detection& d) const;
  static const Vote& leader(const Track& track);

  LabelVoteConfig config_;
  double decay_ = 1.0;  // per frame
  std::vector<Track> tracks_;
};

}  // namespace semvtr
