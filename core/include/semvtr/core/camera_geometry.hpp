#pragma once
// The camera's pinhole and tilt, and what a box's top edge says of how far its object is.

#include <optional>

#include "semvtr/core/types.hpp"

namespace semvtr {

struct CameraLens {
  double hfov_deg = 80.0;   // horizontal field of view (the Bebop 2's stream)
  double pitch_deg = -8.0;  // tilt, negative looking down (the simulated worlds' cameras)
};

// The camera and its height above the floor now and when the keyframe was taught.
struct ViewHeights {
  CameraLens camera;
  double now_m = 0, taught_m = 0;
};
// Both heights, or none when either view's is unknown.
std::optional<ViewHeights> view_heights(const CameraLens& camera, std::optional<double> now_m,
                                        std::optional<double> taught_m);

// Focal length in pixels of an image `width_px` wide.
double focal_px(int width_px, const CameraLens& lens);

// The horizontal distance to an object whose top edge is the box's and lies `drop_m` below the
// camera: the ray through the edge meets that height. Empty when the edge is cut off by the
// image, the top is not clearly below the camera, or its ray is too near the horizon (there a
// pixel of box noise is metres of distance).
// The horizontal distance at which the ray through image row `row_px` lies `drop_m` below the
// camera. Empty when that ray points less than `min_down_rad` below the horizon.
std::optional<double> range_at_row(double row_px, double drop_m, CameraSize image, const CameraLens& lens,
                                   double min_down_rad);

std::optional<double> range_from_top(const Box& box, double drop_m, CameraSize image, const CameraLens& lens,
                                     double border_px);

// `scene` as the camera would see it turned by `turn_rad` (counter-clockwise positive) about its
// vertical axis: each box's left and right edges move along the image row by the change of
// their bearings (the camera's tilt is neglected). Every object is kept, in order; one turned
// out of view lies beyond the image's edge.
Scene turned_view(const Scene& scene, double turn_rad, CameraSize image, const CameraLens& lens);

}  // namespace semvtr
