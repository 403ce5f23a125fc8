#include "detail/decode.hpp"

#include <algorithm>
#include <cmath>

#include "semvtr/core/coco.hpp"

namespace semvtr::detail {
namespace {

constexpr int kSsdMaps = 6;
constexpr float kMinScale = 0.2f, kMaxScale = 0.95f;
constexpr float kScaleY = 10, kScaleX = 10, kScaleH = 5, kScaleW = 5;

struct Shape {
  float scale, aspect;
};

float map_scale(int i) {
  return i >= kSsdMaps ? 1.0f : kMinScale + (kMaxScale - kMinScale) * float(i) / (kSsdMaps - 1);
}

std::vector<Shape> cell_shapes(int map) {
  if (map == 0) return {{0.1f, 1.0f}, {kMinScale, 2.0f}, {kMinScale, 0.5f}};
  const float s = map_scale(map);
  return {{s, 1.0f}, {s, 2.0f}, {s, 0.5f}, {s, 3.0f}, {s, 1.0f / 3}, {std::sqrt(s * map_scale(map + 1)), 1.0f}};
}

int ceil_div(int a, int b) { return (a + b - 1) / b; }

}  // namespace

std::vector<Anchor> ssd_anchors(int input_width, int input_height) {
  std::vector<Anchor> anchors;
  int rows = ceil_div(input_height, 16), cols = ceil_div(input_width, 16);
  for (int map = 0; map < kSsdMaps; ++map) {
    const auto shapes = cell_shapes(map);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        for (const auto& [scale, aspect] : shapes)
          anchors.push_back({(float(r) + 0.5f) / float(rows), (float(c) + 0.5f) / float(cols),
                             scale / std::sqrt(aspect), scale * std::sqrt(aspect)});
    rows = ceil_div(rows, 2);
    cols = ceil_div(cols, 2);
  }
  return anchors;
}

Box decode_ssd_box(const float* e, const Anchor& a) {
  const float y = e[0] / kScaleY * a.h + a.y, x = e[1] / kScaleX * a.w + a.x;
  const float h = std::exp(e[2] / kScaleH) * a.h, w = std::exp(e[3] / kScaleW) * a.w;
  return {x - w / 2, y - h / 2, x + w / 2, y + h / 2};
}

std::vector<Candidate> decode_ssd(const float* encodings, const float* scores, const std::vector<Anchor>& anchors,
                                  int columns, float threshold) {
  std::vector<Candidate> out;
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    const float* row = scores + i * static_cast<std::size_t>(columns);
    const float* best = std::max_element(row + 1, row + columns);
    if (*best < threshold) continue;
    out.push_back({int(best - row) - 1, *best, decode_ssd_box(encodings + 4 * i, anchors[i])});
  }
  return out;
}

std::vector<Candidate> decode_yolo_rows(const float* rows, int count, int columns, float threshold) {
  std::vector<Candidate> out;
  for (int i = 0; i < count; ++i) {
    const float* row = rows + static_cast<std::size_t>(i) * static_cast<std::size_t>(columns);
    const float* best = std::max_element(row + 5, row + columns);
    if (*best < threshold) continue;
    const float x = row[0], y = row[1], w = row[2], h = row[3];
    out.push_back({int(best - row) - 5, *best, {x - w / 2, y - h / 2, x + w / 2, y + h / 2}});
  }
  return out;
}

float distribution_mean(const float* logits, int bins) {
  const float top = *std::max_element(logits, logits + bins);
  float total = 0, weighted = 0;
  for (int i = 0; i < bins; ++i) {
    const float p = std::exp(logits[i] - top);
    total += p;
    weighted += p * float(i);
  }
  return weighted / total;
}

std::vector<Candidate> decode_gfl(const GflLevel& level, int classes, int bins, int input_width, int input_height,
                                  float threshold) {
  std::vector<Candidate> out;
  const std::size_t cells = std::size_t(level.columns) * std::size_t(level.rows);
  const float stride = float(level.stride), w = float(input_width), h = float(input_height);
  for (std::size_t i = 0; i < cells; ++i) {
    const float* row = level.scores + i * std::size_t(classes);
    if (*std::max_element(row, row + classes) < threshold) continue;
    const float* d = level.distributions + i * std::size_t(4 * bins);
    const std::size_t grid_row = i / std::size_t(level.columns), grid_column = i % std::size_t(level.columns);
    const float cx = (float(grid_column) + 0.5f) * stride;
    const float cy = (float(grid_row) + 0.5f) * stride;
    const auto side = [&](int k) { return distribution_mean(d + k * bins, bins) * stride; };
    const Box box{(cx - side(0)) / w, (cy - side(1)) / h, (cx + side(2)) / w, (cy + side(3)) / h};
    for (int c = 0; c < classes; ++c)
      if (row[c] >= threshold) out.push_back({c, row[c], box});
  }
  return out;
}

float iou(const Box& a, const Box& b) {
  const float inter = intersection_area(a, b);
  const float uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0f;
}

std::vector<Detection> class_aware_nms(std::vector<Detection> dets, float max_iou, int max_keep) {
  std::stable_sort(dets.begin(), dets.end(),
                   [](const Detection& a, const Detection& b) { return a.confidence > b.confidence; });
  std::vector<Detection> kept;
  for (auto& d : dets) {
    if (static_cast<int>(kept.size()) >= max_keep) break;
    const bool overlaps = std::any_of(kept.begin(), kept.end(), [&](const Detection& k) {
      return k.class_id == d.class_id && iou(k.box, d.box) > max_iou;
    });
    if (!overlaps) kept.push_back(std::move(d));
  }
  return kept;
}

std::vector<Detection> finish(const std::vector<Candidate>& candidates, const Finishing& how) {
  const auto& map = *how.coco_id_of_label;
  const float w = float(how.frame_width), h = float(how.frame_height);
  std::vector<Detection> dets;
  for (const auto& c : candidates) {
    if (c.label < 0 || static_cast<std::size_t>(c.label) >= map.size()) continue;
    const int id = map[static_cast<std::size_t>(c.label)];
    if (id < 0) continue;
    const std::string name(coco_class_name(id));
    if (std::find(how.ignore_classes.begin(), how.ignore_classes.end(), name) != how.ignore_classes.end()) continue;
    const Box box{std::clamp(c.box.x1 * w, 0.0f, w), std::clamp(c.box.y1 * h, 0.0f, h),
                  std::clamp(c.box.x2 * w, 0.0f, w), std::clamp(c.box.y2 * h, 0.0f, h)};
    if (box.area() <= 0) continue;
    dets.push_back({id, name, box, c.confidence});
  }
  return class_aware_nms(std::move(dets), how.nms_iou, how.max_detections);
}

}  // namespace semvtr::detail
