#include <catch2/catch.hpp>

#include <cmath>

#include "pinhole.hpp"
#include "semvtr/core/angles.hpp"
#include "semvtr/core/lateral_offset.hpp"

using namespace semvtr;

namespace {

constexpr int kChair = 56, kTv = 62, kBottle = 39, kCouch = 57;
struct Place {
  double x, z;
  int cls;
};
const std::vector<Place> kScene = {{-0.6, 2.0, kChair}, {0.5, 4.0, kTv}, {0.1, 3.0, kBottle}, {-1.2, 6.0, kCouch}};

struct Views {
  Scene now, taught;
};

Detection seen(const Box& box, int cls) { return {cls, "", box, 0.9f}; }

// The views of a camera displaced `right_m` to the right, `forward_m` ahead and turned
// `turn_rad` clockwise from the keyframe's camera, and of the keyframe's, of the first n places.
Views view(const test::Pinhole& cam, double right_m, double forward_m = 0, double turn_rad = 0,
           std::size_t n = kScene.size(), const std::vector<Place>& places = kScene) {
  Views out;
  const double c = std::cos(turn_rad), s = std::sin(turn_rad);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = places[i];
    const double x = p.x - right_m, z = p.z - forward_m;
    out.now.objects.push_back(seen(cam.project(c * x - s * z, s * x + c * z, p.cls), p.cls));
    out.taught.objects.push_back(seen(cam.project(p.x, p.z, p.cls), p.cls));
  }
  return out;
}

LateralOffset estimate(const Views& v, const test::Pinhole& cam, double heading_change,
                       const LateralOffsetConfig& config) {
  return estimate_lateral_offset(v.now, v.taught, cam.size(), cam.lens(), heading_change, config);
}

}  // namespace

TEST_CASE("lateral offset with the heading: each object places the camera", "[lateral]") {
  const test::Pinhole cam;  // f = W / 2: a 90 degree field of view
  LateralOffsetConfig config;
  // 0.35 m right, 0.4 m ahead, turned 4 degrees clockwise: known heading, exact answer.
  const double turn = deg_to_rad(4);
  auto views = view(cam, 0.35, 0.4, turn);
  const auto est = estimate(views, cam, -turn, config);
  REQUIRE(est.valid);
  CHECK(est.objects == 4);
  CHECK(est.right_m == Approx(0.35).margin(1e-3));
  // Two agreeing objects are enough; a moved object among three is outvoted.
  CHECK(estimate(view(cam, -0.2, 0, 0, 2), cam, 0.0, config).right_m == Approx(-0.2).margin(1e-3));
  views = view(cam, 0.35, 0.4, turn, 3);
  views.now.objects[2].box = cam.project(1.5, 2.5, kBottle);
  const auto outvoted = estimate(views, cam, -turn, config);
  CHECK(outvoted.objects == 3);
  CHECK(outvoted.right_m == Approx(0.35).margin(1e-3));
}

TEST_CASE("lateral offset with the heading: one object of a class seen more than once may be another", "[lateral]") {
  const test::Pinhole cam;
  LateralOffsetConfig config;
  auto views = view(cam, -0.2, 0, 0, 1);
  views.taught.objects.push_back(seen(cam.project(1.6, 2.0, kChair), kChair));  // another chair
  CHECK_FALSE(estimate(views, cam, 0.0, config).valid);
  // Two that disagree by more than the agreement distance: no answer either.
  views = view(cam, 0.3, 0, 0, 2);
  views.now.objects[1].box = cam.project(0.5 - 0.9, 4.0, kTv);
  CHECK_FALSE(estimate(views, cam, 0.0, config).valid);
}

TEST_CASE("lateral offset with the heading: one object of a class seen once in each view answers alone", "[lateral]") {
  const test::Pinhole cam;
  LateralOffsetConfig config;
  const auto views = view(cam, -0.2, 0, 0, 1);
  const auto est = estimate(views, cam, 0.0, config);
  REQUIRE(est.valid);
  CHECK(est.right_m == Approx(-0.2).margin(1e-3));
  config.trust_lone_object = false;
  CHECK_FALSE(estimate(views, cam, 0.0, config).valid);
}

TEST_CASE("lateral offset with the heading: a lone object of a class the route saw twice near by does not answer",
          "[lateral]") {
  const test::Pinhole cam;
  const auto views = view(cam, -0.2, 0, 0, 1);  // one chair in each view
  const std::vector<int> chairs{kBottle, kChair}, others{kBottle, kTv};
  CHECK_FALSE(estimate_lateral_offset(views.now, views.taught, cam.size(), cam.lens(), 0.0, {}, {}, chairs).valid);
  const auto est = estimate_lateral_offset(views.now, views.taught, cam.size(), cam.lens(), 0.0, {}, {}, others);
  REQUIRE(est.valid);
  CHECK(est.right_m == Approx(-0.2).margin(1e-3));
  // Two objects that agree still answer, look-alikes or not.
  const auto two = view(cam, -0.2, 0, 0, 2);
  const std::vector<int> both{kChair, kTv};
  CHECK(estimate_lateral_offset(two.now, two.taught, cam.size(), cam.lens(), 0.0, {}, {}, both).right_m ==
        Approx(-0.2).margin(1e-3));
}

TEST_CASE("lateral offset with the heading: a foot cut off by the image is placed by its width", "[lateral]") {
  const test::Pinhole cam;
  LateralOffsetConfig config;
  const auto cut = [&cam](Views& v) {  // every box cut at the image's bottom
    for (auto* scene : {&v.now, &v.taught})
      for (auto& d : scene->objects) d.box.y2 = static_cast<float>(cam.height_px);
  };
  auto views = view(cam, 0.3, 0, 0, 2);
  cut(views);
  // Pinhole::project draws 0.5 m wide boxes; the chair's and the tv's typical widths differ from
  // that, so each estimate is the displacement scaled by typical / true width: 0.5 / 0.5 and 1.0 / 0.5.
  const auto est = estimate(views, cam, 0.0, config);
  CHECK(est.objects == 2);
  CHECK_FALSE(est.valid);  // 0.3 and 0.6 m do not agree
  views = view(cam, 0.3, 0, 0, 2, {{-0.6, 2.0, kChair}, {1.2, 3.0, kChair}});
  cut(views);
  CHECK(estimate(views, cam, 0.0, config).right_m == Approx(0.3).margin(1e-3));
}

TEST_CASE("lateral offset with the heading: look-alikes in a row pair with themselves, not their neighbours",
          "[lateral]") {
  const test::Pinhole cam;
  LateralOffsetConfig config;
  // Three chairs 0.7 m apart, 2.5 m ahead; the camera 0.7 m to their right. Now the middle chair
  // sits where the right one was taught, so pairing by image position is off by one.
  const std::vector<Place> row = {{-0.7, 2.5, kChair}, {0.0, 2.5, kChair}, {0.7, 2.5, kChair}};
  const auto views = view(cam, 0.7, 0, 0, 3, row);
  const auto est = estimate(views, cam, 0.0, config);
  REQUIRE(est.valid);
  CHECK(est.objects == 3);
  CHECK(est.right_m == Approx(0.7).margin(1e-3));
}

TEST_CASE("lateral offset: agreeing answers are weighted by inverse squared depth", "[lateral]") {
  // A chair 2 m ahead answers 0.2 m; a tv 4 m ahead, its box moved, answers 0.4 m (within the
  // agreement distance). A bearing error moves an answer in proportion to depth, so the chair counts
  // (d_tv / d_chair)^2 times as much: d = the objects' distances from the camera now.
  const test::Pinhole cam;
  LateralOffsetConfig config;
  auto views = view(cam, 0.2, 0, 0, 2);
  views.now.objects[1].box = cam.project(0.5 - 0.2 - 0.2, 4.0, kTv);
  const double chair = 1 / (0.8 * 0.8 + 2.0 * 2.0), tv = 1 / (0.1 * 0.1 + 4.0 * 4.0);
  const auto est = estimate(views, cam, 0.0, config);
  REQUIRE(est.valid);
  CHECK(est.right_m == Approx((0.2 * chair + 0.4 * tv) / (chair + tv)).margin(1e-3));  // 0.240, not the mean 0.3
}

TEST_CASE("a heading change off by a few degrees shows as the answers' slope against depth", "[lateral]") {
  const test::Pinhole cam;
  LateralOffsetConfig config;
  const double turn = deg_to_rad(4), off = deg_to_rad(2.5);
  const auto views = view(cam, 0.2, 0.3, turn);
  // Told the exact change the answers agree at every depth: no slope, and the depths' spread
  // as weight (objects 1.7-5.7 m ahead of the camera: about 8.75 m^2).
  const auto exact = estimate(views, cam, -turn, config);
  REQUIRE(exact.valid);
  CHECK(exact.heading_error_rad == Approx(0.0).margin(1e-3));
  CHECK(exact.heading_error_weight_m2 == Approx(8.75).margin(0.6));
  // Told a change 2.5 degrees too far counter-clockwise, each answer moves by 2.5 degrees times
  // its depth; the slope says by how much.
  const auto biased = estimate(views, cam, -turn + off, config);
  REQUIRE(biased.valid);
  CHECK(biased.heading_error_rad == Approx(off).margin(0.003));
}

namespace {

constexpr CameraLens kTilted{.hfov_deg = 90, .pitch_deg = -8};  // as the simulated worlds' cameras

// The row of a point `drop_m` below the camera and `ahead_m` ahead of it.
double row(const test::Pinhole& cam, double drop_m, double ahead_m) {
  return cam.height_px / 2 + cam.focal_px * std::tan(std::atan2(drop_m, ahead_m) + deg_to_rad(kTilted.pitch_deg));
}

constexpr int kBench = 13;

// A camera tilted as kTilted `camera_m` above the floor and a bench standing on it along the
// path, centred (x right, z ahead), 1.5 m long: its box spans from the far top edge (the seat
// seen from above) to the near bottom edge, as any box drawn round a seen object does.
Box bench_on_floor(const test::Pinhole& cam, double x, double z, double camera_m, double depth_m = 1.5) {
  const double h = coco_typical_height_m(kBench), tilt = deg_to_rad(-kTilted.pitch_deg);
  const double along = std::cos(tilt) * z + std::sin(tilt) * (camera_m - h / 2);  // the centre's depth
  const double u = cam.width_px / 2 + cam.focal_px * x / along, half_w = cam.focal_px * 0.25 / along;
  return {static_cast<float>(u - half_w), static_cast<float>(row(cam, camera_m - h, z + depth_m / 2)),
          static_cast<float>(u + half_w), static_cast<float>(row(cam, camera_m, z - depth_m / 2))};
}

// Four benches beside the path, seen from `taught_m` above their base (taught) and from `now_m`
// now, the camera now `right_m` to the right of the keyframe's.
Views benches_on_floor(const test::Pinhole& cam, double right_m, double now_m, double taught_m = 1.5) {
  Views out;
  for (const auto& [x, z] : {std::pair{-0.8, 2.5}, {-1.0, 4.5}, {-0.8, 6.5}, {-1.0, 8.5}}) {
    out.now.objects.push_back(seen(bench_on_floor(cam, x - right_m, z, now_m), kBench));
    out.taught.objects.push_back(seen(bench_on_floor(cam, x, z, taught_m), kBench));
  }
  return out;
}

}  // namespace

TEST_CASE("objects standing on the floor are placed by their box's rows and the cameras' heights", "[lateral]") {
  // The box's height spans the bench's seat seen from above, so its size puts a near bench too
  // near: the answers fall short of the 0.3 m offset, the nearer the bench the more.
  const test::Pinhole cam;
  LateralOffsetConfig config;
  config.floor_placement = true;
  const auto views = benches_on_floor(cam, 0.3, 1.7);
  const auto by_size = estimate_lateral_offset(views.now, views.taught, cam.size(), kTilted, 0.0, config);
  REQUIRE(by_size.valid);
  CHECK(by_size.right_m < 0.27);
  const auto on_floor = estimate_lateral_offset(views.now, views.taught, cam.size(), kTilted, 0.0, config,
                                                ViewHeights{kTilted, 1.7, 1.5});
  REQUIRE(on_floor.valid);
  CHECK(on_floor.right_m == Approx(0.3).margin(1e-3));
}

TEST_CASE("on the floor a heading error's slope no longer depends on the sideways offset", "[lateral]") {
  // Read by size the near benches' answers are short of the offset, which looks like a slope
  // against depth; placed on the floor only the 2 degrees the heading is off remain.
  const test::Pinhole cam;
  LateralOffsetConfig config;
  config.floor_placement = true;
  const double off = deg_to_rad(2.0);
  const auto views = benches_on_floor(cam, 0.4, 1.5);
  const auto by_size = estimate_lateral_offset(views.now, views.taught, cam.size(), kTilted, off, config);
  const auto on_floor = estimate_lateral_offset(views.now, views.taught, cam.size(), kTilted, off, config,
                                                ViewHeights{kTilted, 1.5, 1.5});
  REQUIRE(by_size.valid);
  REQUIRE(on_floor.valid);
  CHECK(std::abs(by_size.heading_error_rad - off) > deg_to_rad(0.3));
  CHECK(on_floor.heading_error_rad == Approx(off).margin(deg_to_rad(0.1)));
}

TEST_CASE("an object whose box does not stand on the floor is placed by its size", "[lateral]") {
  // Benches on a platform 1.2 m high, the camera at 1.5 m: read as standing on the floor their
  // bottom rows would put them five times as far as their size says, so the estimate is the size's.
  const test::Pinhole cam;
  LateralOffsetConfig config;
  config.floor_placement = true;
  const auto views = benches_on_floor(cam, 0.3, 0.3, 0.3);
  const auto by_size = estimate_lateral_offset(views.now, views.taught, cam.size(), kTilted, 0.0, config);
  const auto shelf = estimate_lateral_offset(views.now, views.taught, cam.size(), kTilted, 0.0, config,
                                             ViewHeights{kTilted, 1.5, 1.5});
  REQUIRE(shelf.valid);
  CHECK(shelf.right_m == Approx(by_size.right_m).margin(1e-9));
}
