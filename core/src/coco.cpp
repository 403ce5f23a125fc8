#include "semvtr/core/coco.hpp"

#include <array>

namespace semvtr {
namespace {

constexpr std::array<std::string_view, kCocoClassCount> kNames = {
    "person",         "bicycle",    "car",           "motorcycle",    "airplane",     "bus",           "train",
    "truck",          "boat",       "traffic light", "fire hydrant",  "stop sign",    "parking meter", "bench",
    "bird",           "cat",        "dog",           "horse",         "sheep",        "cow",           "elephant",
    "bear",           "zebra",      "giraffe",       "backpack",      "umbrella",     "handbag",       "tie",
    "suitcase",       "frisbee",    "skis",          "snowboard",     "sports ball",  "kite",          "baseball bat",
    "baseball glove", "skateboard", "surfboard",     "tennis racket", "bottle",       "wine glass",    "cup",
    "fork",           "knife",      "spoon",         "bowl",          "banana",       "apple",         "sandwich",
    "orange",         "broccoli",   "carrot",        "hot dog",       "pizza",        "donut",         "cake",
    "chair",          "couch",      "potted plant",  "bed",           "dining table", "toilet",        "tv",
    "laptop",         "mouse",      "remote",        "keyboard",      "cell phone",   "microwave",     "oven",
    "toaster",        "sink",       "refrigerator",  "book",          "clock",        "vase",          "scissors",
    "teddy bear",     "hair drier", "toothbrush",
};

// Typical height of each class's objects in metres (upright, as usually found), same order.
constexpr std::array<double, kCocoClassCount> kTypicalHeights = {
    1.70, 1.00, 1.50, 1.10, 4.00, 3.00, 3.50, 3.00, 1.50, 0.90, 0.70, 0.75, 1.30, 0.80, 0.25, 0.30,
    0.55, 1.60, 0.90, 1.40, 3.00, 1.20, 1.40, 4.50, 0.50, 1.00, 0.30, 0.45, 0.65, 0.03, 1.60, 1.50,
    0.22, 0.80, 0.85, 0.30, 0.12, 1.80, 0.70, 0.25, 0.20, 0.10, 0.19, 0.22, 0.17, 0.08, 0.20, 0.08,
    0.06, 0.08, 0.15, 0.18, 0.06, 0.04, 0.05, 0.12, 0.90, 0.85, 0.80, 0.60, 0.75, 0.75, 0.60, 0.25,
    0.04, 0.03, 0.04, 0.15, 0.30, 0.90, 0.20, 0.20, 1.75, 0.22, 0.30, 0.35, 0.18, 0.40, 0.25, 0.19,
};

// Typical width of each class's objects in metres (as usually seen from the front), same order.
constexpr std::array<double, kCocoClassCount> kTypicalWidths = {
    0.50, 1.70, 4.50, 2.00, 30.0, 11.0, 20.0, 7.00, 5.00, 0.35, 0.30, 0.75, 0.30, 1.50, 0.25, 0.45,
    0.80, 2.20, 1.20, 2.20, 5.00, 1.70, 2.20, 2.50, 0.35, 1.00, 0.35, 0.10, 0.45, 0.25, 0.10, 0.30,
    0.22, 0.80, 0.07, 0.25, 0.80, 0.55, 0.30, 0.08, 0.08, 0.09, 0.03, 0.03, 0.04, 0.18, 0.20, 0.08,
    0.12, 0.08, 0.15, 0.04, 0.18, 0.35, 0.10, 0.25, 0.50, 1.80, 0.50, 1.60, 1.40, 0.40, 1.00, 0.35,
    0.07, 0.05, 0.45, 0.07, 0.50, 0.60, 0.28, 0.55, 0.75, 0.16, 0.30, 0.20, 0.08, 0.35, 0.25, 0.02,
};

// Class `id`'s entry of a per-class table, or `none` when the id is out of range.
template <class T> T entry(const std::array<T, kCocoClassCount>& table, int id, T none) {
  return id < 0 || id >= kCocoClassCount ? none : table[static_cast<std::size_t>(id)];
}

}  // namespace

std::string_view coco_class_name(int id) { return entry(kNames, id, std::string_view{}); }

std::optional<int> coco_class_id(std::string_view name) {
  for (int i = 0; i < kCocoClassCount; ++i)
    if (kNames[static_cast<std::size_t>(i)] == name) return i;
  return std::nullopt;
}

double coco_typical_height_m(int id) { return entry(kTypicalHeights, id, 0.0); }

double coco_typical_width_m(int id) { return entry(kTypicalWidths, id, 0.0); }

}  // namespace semvtr
