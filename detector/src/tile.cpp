#include "detail/tile.hpp"

#include <algorithm>
#include <cmath>

#include "detail/decode.hpp"

namespace semvtr::detail {
namespace {

// Pixels from a tile edge within which a box counts as cut by it.
constexpr float kEdgePx = 2.0f;

bool cut_by_tile(const Box& b, const PixelRect& r, int frame_width, int frame_height) {
  const bool left = r.x > 0 && b.x1 <= r.x + kEdgePx;
  const bool top = r.y > 0 && b.y1 <= r.y + kEdgePx;
  const bool right = r.x + r.width < frame_width && b.x2 >= r.x + r.width - kEdgePx;
  const bool bottom = r.y + r.height < frame_height && b.y2 >= r.y + r.height - kEdgePx;
  return left || top || right || bottom;
}

float overlap_of_smaller(const Box& a, const Box& b) {
  const float smaller = std::min(a.area(), b.area());
  return smaller > 0 ? intersection_area(a, b) / smaller : 0.0f;
}

// Against the detections so far, of any class (a label the closer look gives the same object is
// a flip, not another object).
bool repeats(const Detection& d, const std::vector<Detection>& whole, float max_iou) {
  // Mostly inside: the tile's closer look may find a part of what the frame saw whole.
  constexpr float kInside = 0.7f;
  return std::any_of(whole.begin(), whole.end(), [&](const Detection& w) {
    return iou(w.box, d.box) > max_iou || (w.class_id == d.class_id && overlap_of_smaller(w.box, d.box) > kInside);
  });
}

}  // namespace

PixelRect tile_rect(int frame_width, int frame_height, int side, float center_y) {
  side = std::clamp(side, 1, std::max(1, std::min(frame_width, frame_height)));
  const int x = (frame_width - side) / 2;
  const int y = static_cast<int>(std::floor(center_y * frame_height - 0.5f * side + 0.5f));
  return {x, std::clamp(y, 0, frame_height - side), side, side};
}

std::vector<PixelRect> tile_row(int frame_width, int frame_height, int side, int count, float center_y) {
  const PixelRect middle = tile_rect(frame_width, frame_height, side, center_y);
  const int step = middle.width / 2;
  std::vector<PixelRect> row;
  for (int k = 0; k < count; ++k) {
    PixelRect r = middle;
    r.x = std::clamp(middle.x + (2 * k - (count - 1)) * step / 2, 0, frame_width - r.width);
    row.push_back(r);
  }
  return row;
}

std::vector<Detection> merge_tile(std::vector<Detection> whole, const std::vector<Detection>& tile,
                                  const PixelRect& rect, int frame_width, int frame_height, float max_iou,
                                  int max_keep) {
  for (Detection d : tile) {  // strongest first: of two names for one object the stronger stays
    d.box = {d.box.x1 + rect.x, d.box.y1 + rect.y, d.box.x2 + rect.x, d.box.y2 + rect.y};
    if (cut_by_tile(d.box, rect, frame_width, frame_height)) continue;
    if (!repeats(d, whole, max_iou)) whole.push_back(d);
  }
  std::stable_sort(whole.begin(), whole.end(),
                   [](const Detection& a, const Detection& b) { return a.confidence > b.confidence; });
  if (whole.size() > std::size_t(max_keep)) whole.resize(max_keep);
  return whole;
}

}  // namespace semvtr::detail
