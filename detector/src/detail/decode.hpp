#pragma once
// Turning raw network outputs into detections: SSD anchors and box decoding, YOLO rows,
// class-aware non-maximum suppression. Plain functions, no OpenCV DNN.

#include <string>
#include <vector>

#include "semvtr/core/types.hpp"

namespace semvtr::detail {

// An SSD anchor, normalised to the input: centre (y, x) and size (h, w), all in 0..1.
struct Anchor {
  float y = 0, x = 0, h = 0, w = 0;
};

// The anchors of TF Object Detection API SSD MobileNet (V1/V2) models: 6 feature maps of
// ceil(input / 16), ceil(input / 32), then halving; scales 0.2..0.95 in 5 even steps; aspect
// ratios 1, 2, 1/2, 3, 1/3 plus one box of scale sqrt(s_i * s_i+1); the lowest map has only
// (0.1, 1), (0.2, 2), (0.2, 1/2). Ordered map, row, column, box. 300x300 gives 1917.
std::vector<Anchor> ssd_anchors(int input_width, int input_height);

// Box coder of those models: encoding (ty, tx, th, tw) with scales 10, 10, 5, 5 against
// `anchor`, as a normalised box (x1, y1, x2, y2).
Box decode_ssd_box(const float* encoding, const Anchor& anchor);

// A detection before class mapping and suppression: label index and a normalised box.
struct Candidate {
  int label = -1;
  float confidence = 0;
  Box box;  // 0..1 of the network input, which maps to the whole frame
};

// SSD outputs: `encodings` [anchors x 4] and `scores` [anchors x columns] with column 0 the
// background; each anchor's best class c >= 1 becomes label c - 1 when its score >= threshold.
std::vector<Candidate> decode_ssd(const float* encodings, const float* scores, const std::vector<Anchor>& anchors,
                                  int columns, float threshold);

// OpenCV's Darknet region/yolo layer rows: centre x, centre y, w, h (normalised),
// objectness, then one score per class (already times objectness). Best class per row.
std::vector<Candidate> decode_yolo_rows(const float* rows, int count, int columns, float threshold);

// One level of a NanoDet (GFL) head: a grid of `columns` x `rows` cells, `stride` input pixels
// apart, cell (c, r) centred at ((c + 0.5) * stride, (r + 0.5) * stride). Row-major per cell:
// `scores` [cells x classes] (sigmoid already applied) and `distributions` [cells x 4 * bins]
// (logits over distances 0..bins-1 in strides, to the left, top, right and bottom sides).
struct GflLevel {
  const float* scores = nullptr;
  const float* distributions = nullptr;
  int columns = 0, rows = 0, stride = 0;
};

// The expected value of a distance distribution: softmax over `bins` logits, sum of p_i * i.
float distribution_mean(const float* logits, int bins);

// Every class of a cell whose score >= threshold becomes a candidate (as in GFL's multi-class
// NMS: a cell may be a horse and a cow, NMS is per class); the box is the cell centre minus /
// plus the expected distances (times the stride), normalised by the input size.
std::vector<Candidate> decode_gfl(const GflLevel& level, int classes, int bins, int input_width, int input_height,
                                  float threshold);

float iou(const Box& a, const Box& b);

// Greedy non-maximum suppression within each class: strongest first, a box overlapping a kept
// box of its class by more than `max_iou` is dropped. At most `max_keep`, strongest first.
std::vector<Detection> class_aware_nms(std::vector<Detection> detections, float max_iou, int max_keep);

// What to keep of the candidates and how they map to the frame.
struct Finishing {
  const std::vector<int>* coco_id_of_label = nullptr;  // label index -> COCO id or -1
  std::vector<std::string> ignore_classes;
  int frame_width = 0, frame_height = 0;
  float nms_iou = 0.5f;
  int max_detections = 100;
};

// Maps labels to COCO (dropping unknown and ignored classes), scales boxes to frame pixels,
// clips them to the frame and suppresses duplicates.
std::vector<Detection> finish(const std::vector<Candidate>& candidates, const Finishing& how);

}  // namespace semvtr::detail
