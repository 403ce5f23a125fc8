#include "semvtr/core/types.hpp"

#include <algorithm>

namespace semvtr {

Box Box::scaled(float factor) const {
  const float cx = center_x(), cy = center_y();
  const float hw = 0.5f * width() * factor, hh = 0.5f * height() * factor;
  return {cx - hw, cy - hh, cx + hw, cy + hh};
}

float intersection_area(const Box& a, const Box& b) {
  const float w = std::min(a.x2, b.x2) - std::max(a.x1, b.x1);
  const float h = std::min(a.y2, b.y2) - std::max(a.y1, b.y1);
  return (w > 0 && h > 0) ? w * h : 0.0f;
}

}  // namespace semvtr
