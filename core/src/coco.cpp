#include "semvtr/core/coco.hpp"

#include <array>

namespace semvtr {
namespace {

constexpr std::array<std::string_view, kCocoClassCount> kNames = {
    "person",        "bicycle",      "car",           "motorcycle",    "airplane",
    "bus",           "train",        "truck",         "boat",          "traffic light",
    "fire hydrant",  "stop sign",    "parking meter", "bench",         "bird",
    "cat",           "dog",          "horse",         "sheep",         "cow",
    "elephant",      "bear",         "zebra",         "giraffe",       "backpack",
    "umbrella",      "handbag",      "tie",           "suitcase",      "frisbee",
    "skis",          "snowboard",    "sports ball",   "kite",          "baseball bat",
    "baseball glove", "skateboard",  "surfboard",     "tennis racket", "bottle",
    "wine glass",    "cup",          "fork",          "knife",         "spoon",
    "bowl",          "banana",       "apple",         "sandwich",      "orange",
    "broccoli",      "carrot",       "hot dog",       "pizza",         "donut",
    "cake",          "chair",        "couch",         "potted plant",  "bed",
    "dining table",  "toilet",       "tv",            "laptop",        "mouse",
    "remote",        "keyboard",     "cell phone",    "microwave",     "oven",
    "toaster",       "sink",         "refrigerator",  "book",          "clock",
    "vase",          "scissors",     "teddy bear",    "hair drier",    "toothbrush",
};

}  // namespace

std::string_view coco_class_name(int id) {
  if (id < 0 || id >= kCocoClassCount) return {};
  return kNames[static_cast<std::size_t>(id)];
}

std::optional<int> coco_class_id(std::string_view name) {
  for (int i = 0; i < kCocoClassCount; ++i)
    if (kNames[static_cast<std::size_t>(i)] == name) return i;
  return std::nullopt;
}

}  // namespace semvtr
