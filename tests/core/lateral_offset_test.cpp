#include <catch2/catch.hpp>

#include <cmath>

#include "pinhole.hpp"
#include "semvtr/core/lateral_offset.hpp"

using namespace semvtr;

namespace {

constexpr int kChair = 56, kTv = 62, kBottle = 39, kCouch = 57;
struct Place { double x, z; int cls; };
const std::vector<Place> kScene = {{-0.6, 2.0, kChair}, {0.5, 4.0, kTv}, {0.1, 3.0, kBottle}, {-1.2, 6.0, kCouch}};

// The pairs seen by a camera displaced `right_m` to the right, `forward_m` ahead and turned
// `turn_rad` clockwise from the keyframe's camera.
std::vector<ObjectPair> view(const test::Pinhole& cam, double right_m, double forward_m = 0,
                             double turn_rad = 0, std::size_t n = kScene.size()) {
  std::vector<ObjectPair> out;
  const double c = std::cos(turn_rad), s = std::sin(turn_rad);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = kScene[i];
    const double x = p.x - right_m, z = p.z - forward_m;
    out.push_back({cam.project(c * x - s * z, s * x + c * z, p.cls), cam.project(p.x, p.z, p.cls), p.cls});
  }
  return out;
}

}  // namespace

TEST_CASE("lateral offset with the heading: each object places the camera", "[lateral]") {
  const test::Pinhole cam;  // f = W / 2: a 90 degree field of view
  LateralOffsetConfig config;
  config.camera_hfov_deg = 90;
  // 0.35 m right, 0.4 m ahead, turned 4 degrees clockwise: known heading, exact answer.
  const double turn = 4 * M_PI / 180;
  auto pairs = view(cam, 0.35, 0.4, turn);
  const auto est = estimate_lateral_offset(pairs, cam.size(), -turn, config);
  REQUIRE(est.valid);
  CHECK(est.objects == 4);
  CHECK(est.right_m == Approx(0.35).margin(1e-3));
  // Two agreeing objects are enough; a moved object among three is outvoted.
  CHECK(estimate_lateral_offset(view(cam, -0.2, 0, 0, 2), cam.size(), 0.0, config).right_m == Approx(-0.2).margin(1e-3));
  pairs = view(cam, 0.35, 0.4, turn, 3);
  pairs[2].now = cam.project(1.5, 2.5, kBottle);
  const auto outvoted = estimate_lateral_offset(pairs, cam.size(), -turn, config);
  CHECK(outvoted.objects == 3);
  CHECK(outvoted.right_m == Approx(0.35).margin(1e-3));
}

TEST_CASE("lateral offset with the heading: one object of a class seen more than once may be another", "[lateral]") {
  const test::Pinhole cam;
  LateralOffsetConfig config;
  config.camera_hfov_deg = 90;
  CHECK_FALSE(estimate_lateral_offset(view(cam, -0.2, 0, 0, 1), cam.size(), 0.0, config).valid);
  // Two that disagree by more than the agreement distance: no answer either.
  auto pairs = view(cam, 0.3, 0, 0, 2);
  pairs[1].now = cam.project(0.5 - 0.9, 4.0, kTv);
  CHECK_FALSE(estimate_lateral_offset(pairs, cam.size(), 0.0, config).valid);
}

TEST_CASE("lateral offset with the heading: one object of a class seen once in each view answers alone", "[lateral]") {
  const test::Pinhole cam;
  LateralOffsetConfig config;
  config.camera_hfov_deg = 90;
  auto pairs = view(cam, -0.2, 0, 0, 1);
  pairs[0].unique = true;
  const auto est = estimate_lateral_offset(pairs, cam.size(), 0.0, config);
  REQUIRE(est.valid);
  CHECK(est.right_m == Approx(-0.2).margin(1e-3));
  config.trust_lone_object = false;
  CHECK_FALSE(estimate_lateral_offset(pairs, cam.size(), 0.0, config).valid);
}

TEST_CASE("lateral offset with the heading: a foot cut off by the image is placed by its width", "[lateral]") {
  const test::Pinhole cam;
  LateralOffsetConfig config;
  config.camera_hfov_deg = 90;
  auto pairs = view(cam, 0.3, 0, 0, 2);
  for (auto& p : pairs) p.now.y2 = p.taught.y2 = static_cast<float>(cam.height_px);  // cut at the bottom
  // Pinhole::project draws 0.5 m wide boxes; the chair's and the tv's typical widths differ from
  // that, so each estimate is the displacement scaled by typical / true width: 0.5 / 0.5 and 1.0 / 0.5.
  const auto est = estimate_lateral_offset(pairs, cam.size(), 0.0, config);
  CHECK(est.objects == 2);
  CHECK_FALSE(est.valid);  // 0.3 and 0.6 m do not agree
  pairs = view(cam, 0.3, 0, 0, 1);
  pairs.push_back({cam.project(0.9, 3.0, kChair), cam.project(1.2, 3.0, kChair), kChair});
  for (auto& p : pairs) p.now.y2 = p.taught.y2 = static_cast<float>(cam.height_px);
  CHECK(estimate_lateral_offset(pairs, cam.size(), 0.0, config).right_m == Approx(0.3).margin(1e-3));
}
