#pragma once
// The far-field tile: a second, closer look at the middle of the frame (DetectorConfig::tile_px).
// Plain geometry on boxes, no OpenCV DNN.

#include <vector>

#include "semvtr/core/types.hpp"

namespace semvtr::detail {

struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
  bool operator==(const PixelRect&) const = default;
};

// The square of `side` pixels (at most the frame's shorter side) centred on the frame's middle
// column and at `center_y` (0 top .. 1 bottom) of its height, moved inside the frame.
PixelRect tile_rect(int frame_width, int frame_height, int side, float center_y);

// `count` such squares in a row about the frame's middle, each overlapping the next by half its
// side (an object up to half a tile wide lies whole in one of them), moved inside the frame.
std::vector<PixelRect> tile_row(int frame_width, int frame_height, int side, int count, float center_y);

// The frame's detections so far (the whole frame's, then those of earlier tiles) and those this
// tile adds: a tile detection (boxes in tile pixels)
// is moved into the frame; it is left out when it touches a tile edge inside the frame (the
// object is cut there; the whole frame or the next tile sees it whole) or when it repeats a
// detection so far, this tile's stronger ones included: of any class with an IoU above `max_iou`
// (another name for the same object), of its class lying mostly inside it. Strongest first, at
// most `max_keep`.
std::vector<Detection> merge_tile(std::vector<Detection> whole, const std::vector<Detection>& tile,
                                  const PixelRect& rect, int frame_width, int frame_height, float max_iou,
                                  int max_keep);

}  // namespace semvtr::detail
