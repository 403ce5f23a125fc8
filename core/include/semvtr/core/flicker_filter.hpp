#pragma once
// Detections flicker: a detector misses an object in one frame and sees it in the next, and now
// and then reports something that is not there. The funnel lane reads every frame, so one missed
// object pairs the others differently and the yaw command swings. The filter keeps an object
// while it was seen in enough of the last few frames, at the box it was last seen with.

#include <vector>

#include "semvtr/core/config.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr {

class FlickerFilter {
 public:
  explicit FlickerFilter(FlickerConfig config = {});

  // The objects seen in at least min_seen of the last `frames` scenes (this one included), each
  // with the box and confidence it was last seen with. frames <= 1 passes the scene through.
  Scene update(const Scene& now);

 private:
  struct Track {
    Detection last;
    unsigned seen = 0;  // bit k: seen k frames ago
  };
  int match(const Detection& d, const std::vector<bool>& taken) const;

  FlickerConfig config_;
  std::vector<Track> tracks_;
};

}  // namespace semvtr
