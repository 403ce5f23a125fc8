#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "semvtr/core/angles.hpp"
#include "semvtr/core/coco.hpp"
#include "semvtr/core/similarity.hpp"

using namespace semvtr;

namespace {
Detection det(int cls, float x1, float y1, float x2, float y2, float conf = 0.9f) {
  return {cls, "c" + std::to_string(cls), {x1, y1, x2, y2}, conf};
}
}  // namespace

TEST_CASE("identical boxes score 1", "[similarity]") {
  CHECK(box_similarity({10, 10, 30, 50}, {10, 10, 30, 50}, 4.0f) == Approx(1.0f));
}

TEST_CASE("grown boxes that do not touch score 0", "[similarity]") {
  // 10 px boxes grown x4 span 40 px; centres 100 px apart never touch.
  CHECK(box_similarity({0, 0, 10, 10}, {100, 0, 110, 10}, 4.0f) == 0.0f);
}

TEST_CASE("box similarity is the Dice overlap of the grown boxes", "[similarity]") {
  // Unit-height strips: [0,10] and [5,15] grown x2 about centres: [-5,15] and [0,20] (height 2).
  // Intersection 15 x 2 = 30, areas 40 + 40: Dice = 60 / 80 = 0.75.
  CHECK(box_similarity({0, 0, 10, 1}, {5, 0, 15, 1}, 2.0f) == Approx(0.75f));
}

TEST_CASE("box similarity is symmetric", "[similarity]") {
  const Box a{3, 4, 20, 30}, b{10, 2, 40, 25};
  CHECK(box_similarity(a, b, 4.0f) == Approx(box_similarity(b, a, 4.0f)));
}

TEST_CASE("scaling both boxes about the origin keeps the score", "[similarity]") {
  const Box a{3, 4, 20, 30}, b{10, 2, 40, 25};
  const Box a2{6, 8, 40, 60}, b2{20, 4, 80, 50};
  CHECK(box_similarity(a, b, 4.0f) == Approx(box_similarity(a2, b2, 4.0f)));
}

TEST_CASE("a larger alpha makes distant boxes more alike", "[similarity]") {
  const Box a{0, 0, 10, 10}, b{15, 0, 25, 10};
  CHECK(box_similarity(a, b, 1.0f) == 0.0f);
  CHECK(box_similarity(a, b, 4.0f) > box_similarity(a, b, 2.0f));
}

TEST_CASE("objects of different classes score 0", "[similarity]") {
  CHECK(object_similarity(det(1, 0, 0, 10, 10), det(2, 0, 0, 10, 10), 4.0f) == 0.0f);
}

TEST_CASE("identical scenes score 1 and empty scenes 0", "[similarity]") {
  const SimilarityConfig cfg;
  Scene s{{det(1, 0, 0, 10, 10), det(2, 50, 50, 70, 80)}};
  CHECK(scene_similarity(s, s, cfg) == Approx(1.0f));
  CHECK(scene_similarity(Scene{}, Scene{}, cfg) == 0.0f);
  CHECK(scene_similarity(s, Scene{}, cfg) == 0.0f);
}

TEST_CASE("a missing object lowers the one-to-one score by the larger count", "[similarity]") {
  const SimilarityConfig cfg;
  Scene taught{{det(1, 0, 0, 10, 10), det(2, 100, 100, 120, 130)}};
  Scene current{{det(1, 0, 0, 10, 10)}};
  CHECK(scene_similarity(current, taught, cfg) == Approx(0.5f));
  CHECK(scene_similarity(taught, current, cfg) == Approx(0.5f));
}

TEST_CASE("one-to-one matching does not let two objects use the same taught one", "[similarity]") {
  SimilarityConfig one;
  SimilarityConfig best;
  best.scene_score = SceneScore::best_match;
  Scene taught{{det(5, 0, 0, 10, 10)}};
  Scene current{{det(5, 0, 0, 10, 10), det(5, 0, 0, 10, 10)}};
  CHECK(scene_similarity(current, taught, one) == Approx(0.5f));   // 1 pair / 2 objects
  CHECK(scene_similarity(current, taught, best) == Approx(1.0f));  // authors: both score 1
}

TEST_CASE("the optimal assignment beats greedy on a crossing pair", "[similarity]") {
  // Greedy takes (c0, t0) = best single pair and leaves c1 with nothing; optimal pairs across.
  const SimilarityConfig cfg{1.0f, SceneScore::one_to_one};
  Scene taught{{det(3, 0, 0, 10, 10), det(3, 8, 0, 18, 10)}};
  Scene current{{det(3, 4, 0, 14, 10), det(3, -6, 0, 4, 10)}};
  const SceneMatch m = match_scenes(current, taught, cfg);
  REQUIRE(m.pairs.size() == 2);
  // c0 [4,14] vs t1 [8,18]: 6/10; c1 [-6,4] vs t0 [0,10]: 4/10; sum 1.0 over 2 objects.
  CHECK(m.score == Approx(0.5f));
}

TEST_CASE("the filter keeps confident detections of classes not ignored", "[similarity]") {
  FilterConfig f;
  std::vector<Detection> d = {
      {56, "chair", {0, 0, 1, 1}, 0.9f}, {0, "person", {0, 0, 1, 1}, 0.99f}, {56, "chair", {0, 0, 1, 1}, 0.5f}};
  const Scene s = filter_detections(d, f);
  REQUIRE(s.objects.size() == 1);
  CHECK(s.objects[0].class_name == "chair");
}

TEST_CASE("the scale ratio of matched objects is the median size ratio", "[similarity]") {
  const SimilarityConfig cfg;
  const CameraSize camera{856, 480};
  Scene taught{{det(1, 100, 100, 120, 120), det(2, 300, 100, 310, 110), det(3, 500, 100, 540, 140)}};
  Scene current{{det(1, 95, 95, 125, 125), det(2, 298, 98, 312, 112), det(3, 490, 90, 550, 150)}};
  // Width ratios 30/20, 14/10, 60/40: 1.5, 1.4, 1.5, so the median is 1.5.
  CHECK(median_scale_ratio(current, taught, camera, cfg) == Approx(1.5));
  CHECK_FALSE(median_scale_ratio(Scene{}, taught, camera, cfg).has_value());
  // Of two the smaller: 1.4.
  taught.objects.pop_back(), current.objects.pop_back();
  CHECK(median_scale_ratio(current, taught, camera, cfg) == Approx(1.4));
}

TEST_CASE("a box cut by the image edge is measured by its whole dimension", "[similarity]") {
  const SimilarityConfig cfg;
  const CameraSize camera{856, 480};
  // Cut at the bottom in both views: the height says nothing, the width ratio 60/40 does.
  Scene taught{{det(1, 400, 300, 440, 480)}}, current{{det(1, 390, 280, 450, 480)}};
  CHECK(median_scale_ratio(current, taught, camera, cfg) == Approx(1.5));
  // Cut at the left edge now: the height ratio 120/100.
  Scene left_t{{det(1, 10, 100, 60, 200)}}, left_n{{det(1, 0, 90, 55, 210)}};
  CHECK(median_scale_ratio(left_n, left_t, camera, cfg) == Approx(1.2));
  // Cut both ways: no answer.
  Scene corner_t{{det(1, 0, 400, 50, 480)}}, corner_n{{det(1, 0, 390, 60, 480)}};
  CHECK_FALSE(median_scale_ratio(corner_n, corner_t, camera, cfg).has_value());
}

TEST_CASE("merging adds the objects a neighbouring view saw and the base missed", "[similarity]") {
  const Scene base{{det(56, 460, 300, 590, 470)}};
  // The same chair 4 px off, a second chair 200 px to its left (its grown box would overlap the
  // first at alpha 3, yet it is another object) and a vase.
  const Scene other{{det(56, 464, 300, 594, 472), det(56, 255, 300, 385, 470), det(75, 720, 380, 820, 460)}};
  const Scene merged = merge_scenes(base, {&other});
  REQUIRE(merged.objects.size() == 3);
  CHECK(merged.objects[0] == base.objects[0]);
  CHECK(merged.objects[1] == other.objects[1]);
  CHECK(merged.objects[2] == other.objects[2]);
}

TEST_CASE("merging takes an object once however many views saw it", "[similarity]") {
  const Scene base{{det(56, 460, 300, 590, 470)}};
  const Scene a{{det(75, 720, 380, 820, 460)}}, b{{det(75, 722, 381, 821, 462), det(56, 461, 300, 591, 470)}};
  CHECK(merge_scenes(base, {&a, &b}).objects.size() == 2);
  CHECK(merge_scenes(Scene{}, {}).objects.empty());
}

TEST_CASE("a box steadied over neighbouring views takes each side's median", "[similarity]") {
  // The last view's chair top jumped 30 px up; two neighbours saw it where it was. The vase
  // only the base saw keeps its box, and a second chair far to the left is another object.
  const Scene base{{det(56, 460, 270, 590, 470), det(75, 720, 380, 820, 460)}};
  const Scene a{{det(56, 464, 300, 594, 472), det(56, 100, 300, 230, 470)}}, b{{det(56, 456, 302, 590, 468)}};
  const Scene steady = median_boxes(base, {&a, &b});
  REQUIRE(steady.objects.size() == 2);
  CHECK(steady.objects[0].box == Box{460, 300, 590, 470});
  CHECK(steady.objects[1] == base.objects[1]);
  // Of two views, the mean of the two middle values.
  CHECK(median_boxes(base, {&a}).objects[0].box == Box{462, 285, 592, 471});
}

namespace {

// The image row of a point `drop_m` below a camera tilted by `lens.pitch_deg`, `range_m` ahead.
float row_of(double drop_m, double range_m, CameraSize image, const CameraLens& lens) {
  const double below_axis = std::atan(drop_m / range_m) + deg_to_rad(lens.pitch_deg);
  return static_cast<float>(0.5 * image.height_px + focal_px(image.width_px, lens) * std::tan(below_axis));
}

}  // namespace

TEST_CASE("a box's top edge gives its object's distance", "[similarity]") {
  const CameraLens lens;  // 80 degrees wide, tilted 8 degrees down
  const CameraSize image{856, 480};
  CHECK(focal_px(856, lens) == Approx(428 / std::tan(deg_to_rad(40))));
  // A chair top 0.6 m below the camera, 2 m ahead.
  const Box box{400, row_of(0.6, 2.0, image, lens), 500, 480};
  REQUIRE(range_from_top(box, 0.6, image, lens, 2.0));
  CHECK(*range_from_top(box, 0.6, image, lens, 2.0) == Approx(2.0).epsilon(1e-4));
  CHECK_FALSE(range_from_top({400, 1, 500, 480}, 0.6, image, lens, 2.0));  // the top cut off
  CHECK_FALSE(range_from_top(box, 0.1, image, lens, 2.0));                 // the top at the camera's height
  CHECK_FALSE(range_from_top({400, row_of(0.6, 30.0, image, lens), 500, 480}, 0.6, image, lens, 2.0));  // 1 deg down
}

TEST_CASE("with a position tolerance a bigger look-alike nearer the centre tells no size", "[similarity]") {
  const SimilarityConfig cfg;
  const CameraSize image{856, 480};
  // Taught: a clock 60 px wide centred 228 px left of the centre (u = 200). Seen 1.2 times as
  // large it sits at 428 - 1.2 * 228 = 154 if it is the same clock seen from nearer.
  const Scene taught{{det(74, 170, 100, 230, 160)}};
  const Scene nearer{{det(74, 118, 100, 190, 172)}};   // centre 154, 72 px wide
  const Scene central{{det(74, 214, 100, 286, 172)}};  // centre 250: 96 px off (tolerance 43 + 36)
  CHECK(median_scale_ratio(nearer, taught, image, cfg, 2.0, std::nullopt, 43.0) == Approx(1.2));
  CHECK(median_scale_ratio(central, taught, image, cfg) == Approx(1.2));  // no tolerance: every pair
  CHECK_FALSE(median_scale_ratio(central, taught, image, cfg, 2.0, std::nullopt, 43.0));
}

TEST_CASE("a view turned left moves each box edge right by the change of its bearing", "[similarity]") {
  const CameraLens lens;  // 80 deg: f = 428 / tan 40 deg = 510.07 px on 856 px
  const CameraSize image{856, 480};
  const double f = focal_px(856, lens), turn = deg_to_rad(10);
  // Edges at the centre and 100 px right of it: bearings 0 and atan(100 / f).
  const Scene seen{{det(56, 428, 200, 528, 300)}};
  const Scene turned = turned_view(seen, turn, image, lens);
  REQUIRE(turned.objects.size() == 1);
  CHECK(turned.objects[0].box.x1 == Approx(428 + f * std::tan(turn)));
  CHECK(turned.objects[0].box.x2 == Approx(428 + f * std::tan(std::atan(100 / f) + turn)));
  CHECK(turned.objects[0].box.y1 == 200);  // rows stay (the tilt is neglected)
  // Turned back, the view is as seen.
  const Box back = turned_view(turned, -turn, image, lens).objects[0].box;
  CHECK(back.x1 == Approx(428).margin(1e-3));
  CHECK(back.x2 == Approx(528).margin(1e-3));
  // Turned 90 deg, it is kept, in order, beyond the image's right edge.
  CHECK(turned_view(seen, std::numbers::pi / 2, image, lens).objects[0].box.x1 > 856);
}

TEST_CASE("with the view heights the scale ratio is the distance its top edge gives", "[similarity]") {
  const SimilarityConfig cfg;
  const CameraSize image{856, 480};
  const ViewHeights heights{{}, 1.5, 1.5};
  const double drop = 1.5 - coco_typical_height_m(56);  // a chair's top below the camera
  // Cut at the bottom and, seen obliquely from farther, as wide as taught: 2.5 m now, 2 m taught.
  const Scene taught{{det(56, 400, row_of(drop, 2.0, image, heights.camera), 500, 480)}};
  const Scene now{{det(56, 400, row_of(drop, 2.5, image, heights.camera), 500, 480)}};
  CHECK(median_scale_ratio(now, taught, image, cfg) == Approx(1.0));  // the widths say: there
  CHECK(median_scale_ratio(now, taught, image, cfg, 2.0, heights) == Approx(0.8).epsilon(1e-3));
  // Whole in both views (a far object): the widths still tell, 60 / 40.
  const Scene far_t{{det(56, 400, 200, 440, 300)}}, far_n{{det(56, 390, 195, 450, 305)}};
  CHECK(median_scale_ratio(far_n, far_t, image, cfg, 2.0, heights) == Approx(1.5));
}
