#pragma once
// Degrees and radians: files, configuration and reports speak degrees, the maths radians.

#include <numbers>

namespace semvtr {

constexpr double deg_to_rad(double deg) { return deg * std::numbers::pi / 180; }
constexpr double rad_to_deg(double rad) { return rad * 180 / std::numbers::pi; }

// Radians in one degree, for the simulator's sums that scale by it: x * kRadiansPerDegree can
// differ from deg_to_rad(x) in the last bit, and the published figures were computed so.
inline constexpr double kRadiansPerDegree = deg_to_rad(1);

}  // namespace semvtr
