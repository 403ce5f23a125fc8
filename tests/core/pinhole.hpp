#pragma once
// A top-down pinhole camera for hand-checkable test scenes: objects at (X right, Z ahead) metres
// in the camera's frame, projected to boxes by u = cx + f X / Z and height f H / Z.

#include "semvtr/core/camera_geometry.hpp"
#include "semvtr/core/coco.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr::test {

struct Pinhole {
  double focal_px = 500, width_px = 1000, height_px = 500;

  // The box of an object of class `cls` (its typical height) centred at (x, z), `width_m` wide.
  Box project(double x, double z, int cls, double width_m = 0.5) const {
    const double u = width_px / 2 + focal_px * x / z, half_w = focal_px * width_m / (2 * z);
    const double h = focal_px * coco_typical_height_m(cls) / z, v = height_px / 2;
    return {static_cast<float>(u - half_w), static_cast<float>(v - h / 2), static_cast<float>(u + half_w),
            static_cast<float>(v + h / 2)};
  }
  CameraSize size() const { return {static_cast<int>(width_px), static_cast<int>(height_px)}; }
  // Its field of view for the estimates that take a lens: f = W / 2 is 90 degrees.
  static constexpr CameraLens lens() { return {.hfov_deg = 90}; }
};

}  // namespace semvtr::test
