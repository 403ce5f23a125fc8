#pragma once
// How far the camera stands to the side of where a keyframe was taught, from the objects the two
// views share (ours; the paper's funnel lane has no lateral term).
//
// With the vehicle's heading relative to the keyframe's (both from its AHRS), each object placed
// in both camera frames (bearing from the focal length, depth from its class's typical height)
// gives the displacement on its own; a consensus of them resists a moved object.
// A heading error b (two flights' compasses disagree by a few degrees) adds about b * Z_i to
// object i's answer: 2 degrees at 3 m is 0.1 m. Without the heading a sideways displacement and a
// turn look alike unless the objects' depths differ, and a fit of image shift against inverse
// depth hardly tracked the true offset in the simulator (r = 0.04 to 0.19; docs/experiments.md),
// so there is no estimate without it.

#include <optional>
#include <span>
#include <vector>

#include "semvtr/core/camera_geometry.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr {

struct LateralOffsetConfig {
  double border_px = 2.0;     // boxes this close to an image edge are cut off there
  double agreement_m = 0.25;  // answers this close agree
  int min_agreeing = 2;       // ... and this many must agree (one object may have moved)
  // One placed object answers alone when its class is seen once in each view and nothing else can
  // be placed (so the two boxes are the same object), unless it is one of the look-alikes given.
  bool trust_lone_object = true;
  // Objects standing on the floor are placed by their box's rows and the cameras' heights (below)
  // when both views allow it: a box's height also spans the top surface seen from above, so the
  // size prior alone puts near objects too close and reads a sideways offset short there. Off: it
  // makes the estimate and the compass learnt truer but the repeats no more successful
  // (docs/experiments.md, session 17).
  bool floor_placement = false;
};

struct LateralOffset {
  bool valid = false;  // false: no consensus of at least min_agreeing objects
  double right_m = 0;  // the camera's displacement to the right of the keyframe's, metres
  int objects = 0;     // objects that could be placed
  // The consensus' answers against each object's lever (about its depth): a heading change off
  // by e radians moves an answer by e times its lever, so the fitted slope is e (counter-clockwise
  // positive); its weight is the levers' spread, the sum of (lever - mean)^2 in m^2 (0: no spread).
  double heading_error_rad = 0;
  double heading_error_weight_m2 = 0;
};

// Every object of the current view may be any object of its class in the keyframe: each such
// candidate pair places the camera, and the answer is the largest group of candidates that agree
// and pair objects one to one, its answers weighted by inverse squared depth (a bearing error from
// box noise or the compass moves an answer in proportion to the object's distance). At a sideways
// offset look-alikes in a row pair by image position with their neighbours, while the true pairs
// still agree with each other (docs/experiments.md, "Parameters and their evidence").
// heading_change_rad: the vehicle's heading now minus when taught (counter-clockwise: turned left);
// the lens gives the bearings and the tilt. With both heights an object whose bottom row and
// height agree with standing on the floor is placed by its near bottom edge (bottom row, camera
// height) and its far top edge (top row, class height), at their middle; else by its size.
// look_alikes: classes (ascending) the route saw two of near the keyframe (look_alikes.hpp),
// which never answer alone.
LateralOffset estimate_lateral_offset(const Scene& now, const Scene& taught, CameraSize camera, const CameraLens& lens,
                                      double heading_change_rad, const LateralOffsetConfig& config = {},
                                      const std::optional<ViewHeights>& heights = std::nullopt,
                                      std::span<const int> look_alikes = {});

}  // namespace semvtr
