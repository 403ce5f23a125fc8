#pragma once
// How alike two objects and two scenes are (method.md, "Similarity").

#include <optional>
#include <vector>

#include "semvtr/core/camera_geometry.hpp"
#include "semvtr/core/config.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr {

// Dice overlap of the two boxes after scaling each by `alpha` about its centre:
// 2 |A ∩ B| / (|A| + |B|); 1 for identical boxes, 0 when the grown boxes do not touch.
float box_similarity(const Box& a, const Box& b, float alpha);
// box_similarity for objects of the same class; 0 for different classes.
float object_similarity(const Detection& a, const Detection& b, float alpha);

// One matched pair: index into the current scene, index into the taught scene, its score.
struct ObjectMatch {
  int current = -1;
  int taught = -1;
  float score = 0;
  bool operator==(const ObjectMatch&) const = default;
};

struct SceneMatch {
  float score = 0;                 // S_I in 0..1
  std::vector<ObjectMatch> pairs;  // the pairs that made the score (score > 0)
};

// S_I of `current` against `taught` with the pairs behind it. one_to_one: optimal one-to-one
// matching of same-class objects, summed, divided by the larger object count. best_match (the
// authors' code): each current object's best same-class score, divided by the current count.
// Two empty scenes score 0.
SceneMatch match_scenes(const Scene& current, const Scene& taught, const SimilarityConfig& config);
float scene_similarity(const Scene& current, const Scene& taught, const SimilarityConfig& config);

// Lower median over the matched pairs of how much nearer the object is now than when taught (1:
// as near; a size ratio now / taught). A near object's box is cut by the image's bottom: with the
// view heights, the distances its top edge gives (a near box's width grows as the view turns
// round the object: short of the arena's end its chairs, seen obliquely, looked as wide as
// taught). Else the widths where both boxes are clear of the image's left and right edges (by
// border_px; a far object's top edge lies too near the horizon to tell); else the heights where
// both are clear of the top and bottom. With a position tolerance, a pair counts only where its
// box sits as its ratio says, within that many pixels (plus half the box's width) of the taught
// offset from the image's centre times the ratio: a bigger look-alike nearer the centre is not
// the taught object seen from nearer. Empty when no pair can tell.
std::optional<double> median_scale_ratio(const Scene& current, const Scene& taught, CameraSize camera,
                                         const SimilarityConfig& config, double border_px = 2.0,
                                         const std::optional<ViewHeights>& heights = std::nullopt,
                                         double position_tolerance_px = 0.0);

// `base` plus each object of `others` (in order) that no object gathered so far of its class
// overlaps (unscaled Dice >= 0.5): the detector misses some objects in any one frame, so
// keyframes a few centimetres apart complete each other's view.
Scene merge_scenes(Scene base, const std::vector<const Scene*>& others);

// `base` with each object's box replaced by the per-side median of its own and those of the
// objects of `others` it overlaps (same class, unscaled Dice >= 0.5): one keyframe's box jitters
// by tens of pixels, the median of a few taken centimetres apart does not.
Scene median_boxes(Scene base, const std::vector<const Scene*>& others);

// The detections a scene descriptor keeps: confidence >= threshold, class not ignored.
Scene filter_detections(const std::vector<Detection>& detections, const FilterConfig& config);

}  // namespace semvtr
