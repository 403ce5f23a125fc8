#pragma once
// How many of a reference frame's detections another reading of it kept, for the detector benches.

#include <vector>

#include "detail/decode.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr::bench {

// Detections of `reference` with one of `seen` of the same class overlapping by IoU >= 0.5.
inline int kept(const std::vector<Detection>& reference, const std::vector<Detection>& seen) {
  int n = 0;
  for (const auto& r : reference)
    for (const auto& d : seen)
      if (d.class_id == r.class_id && detail::iou(r.box, d.box) >= 0.5f) {
        ++n;
        break;
      }
  return n;
}

}  // namespace semvtr::bench
