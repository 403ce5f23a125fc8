#include "semvtr/core/types.hpp"

#include <algorithm>

namespace semvtr {

Box Box::scaled(float factor) const {
  const float cx = center_x(), cy = center_y();
  const float hw = 0.5f * width() * factor, hh = 0.5f * height() * factor;
  return {cx - hw, cy - hh, cx + hw, cy + hh};
}

float grown_iou(const Box& a, const Box& b, float grow) {
  const Box ga = a.scaled(grow), gb = b.scaled(grow);
  const float inter = intersection_area(ga, gb);
  const float uni = ga.area() + gb.area() - inter;
  return uni > 0 ? inter / uni : 0.0f;
}

bool clear_x(const Box& b, CameraSize camera, double border_px) {
  return b.x1 > border_px && b.x2 < camera.width_px - border_px && b.width() > 0;
}

bool clear_y(const Box& b, CameraSize camera, double border_px) {
  return b.y1 > border_px && b.y2 < camera.height_px - border_px && b.height() > 0;
}

}  // namespace semvtr
