#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <numbers>
#include <optional>

#include "keyframes.hpp"
#include "pinhole.hpp"
#include "semvtr/core/angles.hpp"
#include "semvtr/core/funnel_controller.hpp"

using namespace semvtr;

namespace {

Detection obj(float cx, float w = 40, int cls = 56) { return {cls, "chair", {cx - w / 2, 200, cx + w / 2, 260}, 0.9f}; }

// A route of identical keyframes with one object at `cx` on a 1000 px wide image.
std::shared_ptr<const Route> still_route(float cx, int keyframes = 40) {
  Route r;
  r.camera = {1000, 500};
  for (int i = 0; i < keyframes; ++i) r.keyframes.push_back(test::keyframe(Scene{{obj(cx)}}, i * 0.2));
  return std::make_shared<const Route>(r);
}

// Gain 8 (the paper: 12); yaw or forward, never both, as the paper flew.
ControllerConfig cfg() {
  ControllerConfig c;
  c.decouple = true;
  return c;
}

}  // namespace

TEST_CASE("funnel landmark: the paper's cases by hand", "[funnel]") {
  // c = 0.3 > d = 0.1 > 0: phi = 0.2 / sqrt(2) = 0.1414, min(c, phi) = 0.1414.
  CHECK(funnel_landmark(0.3, 0.1, 1.0) == Approx(0.2 / std::sqrt(2.0)));
  // c = -0.3 < d = -0.1: phi = -0.1414, max(c, phi) = -0.1414.
  CHECK(funnel_landmark(-0.3, -0.1, 1.0) == Approx(-0.2 / std::sqrt(2.0)));
  // c just right of centre, far from d: limited by c itself.
  CHECK(funnel_landmark(0.05, -0.4, 2.0) == Approx(0.1));
  // Inside the funnel: no correction.
  CHECK(funnel_landmark(0.1, 0.3, 1.0) == 0.0);
  CHECK(funnel_landmark(-0.1, -0.3, 1.0) == 0.0);
}

TEST_CASE("an object right of where the keyframe has it turns the drone right", "[funnel]") {
  // Taught at u = 700 (x = 0.2); now at u = 800 (x = 0.3): turn right = clockwise = yaw < 0.
  FunnelController fc(still_route(700), cfg(), SimilarityConfig{}, CameraLens{});
  const ControlOutput out = fc.control(Scene{{obj(800)}}, KeyframeIndex{0});
  CHECK(out.theta_funnel > 0);
  CHECK(out.command.yaw_rate < 0);
  CHECK(out.command.forward == 0.0);  // decoupled: yaw only
  REQUIRE(out.explanation.size() == 1);
  CHECK(out.explanation[0].theta > 0);
}

TEST_CASE("by default the drone turns and flies on, slowed in proportion to the heading error", "[funnel]") {
  const ControllerConfig c;  // coupled
  FunnelController fc(still_route(700), c, SimilarityConfig{}, CameraLens{});
  const ControlOutput out = fc.control(Scene{{obj(800)}}, KeyframeIndex{0});
  REQUIRE(out.theta_total > c.yaw_deadband);
  CHECK(out.command.yaw_rate == Approx(-out.theta_total));
  CHECK(out.command.forward == Approx(c.forward_speed * (1 - out.theta_total / c.max_yaw)));
  CHECK(out.command.forward > 0);
}

TEST_CASE("an object left of where the keyframe has it turns the drone left", "[funnel]") {
  FunnelController fc(still_route(300), cfg(), SimilarityConfig{}, CameraLens{});
  const ControlOutput out = fc.control(Scene{{obj(200)}}, KeyframeIndex{0});
  CHECK(out.theta_funnel < 0);
  CHECK(out.command.yaw_rate > 0);
}

TEST_CASE("inside the funnel the drone flies straight on", "[funnel]") {
  // Taught at 800 (x = 0.3), now at 700 (x = 0.2): it will drift outwards as we approach.
  FunnelController fc(still_route(800), cfg(), SimilarityConfig{}, CameraLens{});
  const ControlOutput out = fc.control(Scene{{obj(700)}}, KeyframeIndex{0});
  CHECK(out.theta_funnel == 0.0);
  CHECK(out.command.yaw_rate == 0.0);
  CHECK(out.command.forward == Approx(cfg().forward_speed));
}

TEST_CASE("the virtual funnel anticipates a turn the taught path makes ahead", "[funnel]") {
  // The taught path turns right: objects slide left through the keyframes.
  Route r;
  r.camera = {1000, 500};
  for (int i = 0; i < 60; ++i) r.keyframes.push_back(test::keyframe(Scene{{obj(900.0f - 10.0f * i)}}, i * 0.2));
  FunnelController fc(std::make_shared<const Route>(r), cfg(), SimilarityConfig{}, CameraLens{});
  // Keyframe i (x = 0.4 - 0.01 i) vs i + 1: c > d > 0 while right of centre: theta > 0.
  CHECK(fc.virtual_theta(KeyframeIndex{0}) > 0);
}

TEST_CASE("near the route's end the virtual funnel counts the steps past it as straight", "[funnel]") {
  // Objects slide 10 px left per keyframe on a 1000 px image: each step's three edges give
  // gain 8 * 0.01 / sqrt(2) = 0.0566 (c > d > 0, phi < c).
  Route r;
  r.camera = {1000, 500};
  for (int i = 0; i < 30; ++i) r.keyframes.push_back(test::keyframe(Scene{{obj(900.0f - 10.0f * i)}}, i * 0.2));
  const auto route = std::make_shared<const Route>(r);
  ControllerConfig c = cfg();
  c.lookahead_window = 10;
  const double step = 8.0 * 0.01 / std::sqrt(2.0);
  const FunnelController straight(route, c, SimilarityConfig{}, CameraLens{});
  CHECK(straight.virtual_theta(KeyframeIndex{0}) == Approx(step).epsilon(1e-3));
  // From keyframe 24 five steps are left of ten: (5 * step + 5 * 0) / 10.
  CHECK(straight.virtual_theta(KeyframeIndex{24}) == Approx(0.5 * step).epsilon(1e-3));
  CHECK(straight.virtual_theta(KeyframeIndex{29}) == 0.0);
  c.lookahead_straight_past_end = false;  // the mean of the steps left
  const FunnelController left(route, c, SimilarityConfig{}, CameraLens{});
  CHECK(left.virtual_theta(KeyframeIndex{24}) == Approx(step).epsilon(1e-3));
}

TEST_CASE("the altitude term descends when objects sit lower than taught", "[funnel]") {
  ControllerConfig c = cfg();
  c.altitude_control = true;
  FunnelController fc(still_route(500), c, SimilarityConfig{}, CameraLens{});
  Detection lower = obj(500);
  lower.box.y1 += 50, lower.box.y2 += 50;  // 50 px lower on a 500 px high image: +0.1
  const ControlOutput out = fc.control(Scene{{lower}}, KeyframeIndex{0});
  CHECK(out.theta_total == 0.0);
  CHECK(out.vertical_error == Approx(0.1));
  CHECK(out.command.vertical == Approx(-0.1));
}

TEST_CASE("not localized: rotate on the spot, never forward", "[funnel]") {
  FunnelController fc(still_route(500), cfg(), SimilarityConfig{}, CameraLens{});
  const ControlOutput out = fc.search();
  CHECK(out.command.forward == 0.0);
  CHECK(out.command.yaw_rate == cfg().search_yaw);
}

namespace {

// A controller on a route taught standing still: ten keyframes of `taught`, facing `heading_rad`.
FunnelController taught_standing(const test::Pinhole& cam, const Scene& taught, double heading_rad) {
  Route r;
  r.camera = cam.size();
  for (int i = 0; i < 10; ++i) r.keyframes.push_back(test::keyframe(taught, i * 0.2, heading_rad));
  return FunnelController(std::make_shared<const Route>(r), cfg(), SimilarityConfig{}, cam.lens());
}

}  // namespace

TEST_CASE("displaced left of the taught path, the drone strafes right", "[funnel]") {
  // Two chairs 2 m and 5 m ahead, seen from 0.3 m left of where they were taught, same heading.
  // (The pinhole's f = W / 2 is a 90 degree field of view.)
  const test::Pinhole cam;
  const ControllerConfig c = cfg();
  const auto at = [&](double x, double z) { return Detection{56, "chair", cam.project(x, z, 56), 0.9f}; };
  const FunnelController fc = taught_standing(cam, Scene{{at(-0.5, 2.0), at(0.8, 5.0)}}, 0.7);
  const Scene now{{at(-0.2, 2.0), at(1.1, 5.0)}};
  VehicleState vehicle;
  vehicle.heading_rad = 0.7;
  const ControlOutput out = fc.control(now, KeyframeIndex{0}, vehicle);
  REQUIRE(out.lateral.valid);
  CHECK(out.lateral.right_m == Approx(-0.3).margin(1e-3));
  CHECK(out.command.lateral == Approx(-0.3 * c.lateral_gain).margin(1e-3));  // left positive: right
  // Without the heading a turn and a displacement look alike: no strafe.
  CHECK(fc.control(now, KeyframeIndex{0}).command.lateral == 0.0);
}

TEST_CASE("one object alone strafes only when its class is seen once in both views", "[funnel]") {
  // One chair 2 m ahead, taught 0.3 m further right than it is seen now: the drone is 0.3 m left.
  const test::Pinhole cam;
  const auto at = [&](int cls, double x, double z) { return Detection{cls, "", cam.project(x, z, cls), 0.9f}; };
  const FunnelController fc = taught_standing(cam, Scene{{at(56, -0.5, 2.0)}}, 0.0);
  VehicleState vehicle;
  vehicle.heading_rad = 0.0;
  const ControlOutput alone = fc.control(Scene{{at(56, -0.2, 2.0)}}, KeyframeIndex{0}, vehicle);
  REQUIRE(alone.lateral.valid);
  CHECK(alone.lateral.right_m == Approx(-0.3).margin(1e-3));
  // A second chair in view (out of the lane's reach): which one was taught is no longer sure.
  const ControlOutput two = fc.control(Scene{{at(56, -0.2, 2.0), at(56, 3.0, 2.0)}}, KeyframeIndex{0}, vehicle);
  CHECK(two.lateral.objects == 1);
  CHECK_FALSE(two.lateral.valid);
  CHECK(two.command.lateral == 0.0);
}

TEST_CASE("one chair alone does not strafe near where the route saw two chairs", "[funnel]") {
  // The route's first 10 keyframes saw two chairs 0.8 m apart 2 m ahead, its last 10 the left one
  // only (0.05 m of path apart). Now 0.8 m right of the path, only the right chair is in view: it
  // sits where the left one was taught, so it alone would say the drone is on the path.
  const test::Pinhole cam;
  const auto at = [&](double x) { return Detection{56, "chair", cam.project(x, 2.0, 56), 0.9f}; };
  Route r;
  r.camera = cam.size();
  for (int i = 0; i < 20; ++i) {
    r.keyframes.push_back(test::keyframe(i < 10 ? Scene{{at(-0.4), at(0.4)}} : Scene{{at(-0.4)}}, i * 0.2, 0.0));
    r.keyframes.back().odometer_m = 0.05 * i;
  }
  const auto route = std::make_shared<const Route>(r);
  const Scene now{{at(-0.4)}};
  VehicleState vehicle;
  vehicle.heading_rad = 0.0;
  ControllerConfig c = cfg();
  c.lateral_look_alikes.reach_m = 0.32;  // keyframe 9 (0.45 m) reaches keyframe 15 (0.75 m), not 16
  const FunnelController fc(route, c, {}, cam.lens());
  CHECK_FALSE(fc.control(now, KeyframeIndex{15}, vehicle).lateral.valid);
  const ControlOutput away = fc.control(now, KeyframeIndex{16}, vehicle);
  REQUIRE(away.lateral.valid);  // beyond the reach the chair answers alone again
  CHECK(away.lateral.right_m == Approx(0.0).margin(1e-3));
  c.lateral_lone_away_from_look_alikes = false;
  CHECK(FunnelController(route, c, {}, cam.lens()).control(now, KeyframeIndex{15}, vehicle).lateral.valid);
}

TEST_CASE("with the vehicle's altitude the taught altitude is held", "[funnel]") {
  Route r = *still_route(500);
  for (auto& k : r.keyframes) k.altitude_m = 1.5;
  FunnelController fc(std::make_shared<const Route>(r), cfg(), SimilarityConfig{}, CameraLens{});
  VehicleState high;
  high.altitude_m = 1.8;
  // 0.3 m too high at gain 1 per metre: descend at 0.3.
  CHECK(fc.control(Scene{{obj(500)}}, KeyframeIndex{3}, high).command.vertical == Approx(-0.3));
  CHECK(fc.control(Scene{{obj(500)}}, KeyframeIndex{3}).command.vertical == 0.0);  // altitude unknown
}

TEST_CASE("with both headings the drone turns towards the heading taught ahead", "[funnel]") {
  Route r = *still_route(500);
  for (auto& kf : r.keyframes) kf.heading_rad = 0.0;
  FunnelController fc(std::make_shared<const Route>(r), cfg(), SimilarityConfig{}, CameraLens{});
  // The object sits where it was taught (no funnel term), but the vehicle faces 0.5 rad to the
  // right (clockwise) of the taught heading: theta = -0.15 * 0.5, so yaw left by 0.075.
  const VehicleState turned{{}, -0.5, {}, {}};
  const ControlOutput out = fc.control(Scene{{obj(500)}}, KeyframeIndex{0}, turned);
  CHECK(out.theta_total == Approx(-0.075));
  CHECK(out.command.yaw_rate == Approx(0.075));
  CHECK(out.command.forward == 0.0);  // decoupled: |theta| is over the deadband
  // Without the vehicle's heading there is nothing to compare.
  CHECK(fc.control(Scene{{obj(500)}}, KeyframeIndex{0}).theta_total == 0.0);
}

namespace {

// Ten keyframes facing east with a chair at u = east_u, then twenty turned 60 deg right with it
// at u = turned_u (a 1000 x 500 image).
Route corner_route(float east_u, float turned_u) {
  Route r;
  r.camera = {1000, 500};
  for (int i = 0; i < 30; ++i) {
    const bool turned = i >= 10;
    r.keyframes.push_back(
        test::keyframe(Scene{{obj(turned ? turned_u : east_u)}}, i * 0.2, turned ? -std::numbers::pi / 3 : 0.0));
  }
  return r;
}

}  // namespace

TEST_CASE("past a corner, keyframes taught facing away do not steer the funnel", "[funnel]") {
  // Ten keyframes facing east show a chair at u = 350; the twenty after the corner face 60 deg
  // to the right and show another chair at u = 200, which the one seen now (u = 300) pairs with.
  const Route r = corner_route(350.0f, 200.0f);
  ControllerConfig c = cfg();
  c.compare_max_turn_from_match_deg = 0.0;  // the drone's heading alone (the match's: the next case)
  FunnelController fc(std::make_shared<const Route>(r), c, SimilarityConfig{}, CameraLens{});
  const Scene now{{obj(300)}};
  const double before_corner = fc.image_theta(now, KeyframeIndex{0});
  REQUIRE(before_corner < 0);                              // c = -0.2 < d = -0.15: turn left
  REQUIRE(fc.image_theta(now, KeyframeIndex{10}) == 0.0);  // c = -0.2 > d = -0.3: inside the funnel
  VehicleState facing_east;
  facing_east.heading_rad = 0.0;
  CHECK(fc.control(now, KeyframeIndex{0}, facing_east).theta_funnel == Approx(before_corner));
  CHECK(fc.control(now, KeyframeIndex{0}).theta_funnel == Approx(before_corner / 3));  // no heading: all 30
}

TEST_CASE("a drone yawed early towards a corner leaves the corner's keyframes out of its funnel", "[funnel]") {
  // Ten keyframes facing east show a chair at u = 350; the twenty after the corner face 60 deg to
  // the right and show it at u = 300, where it is seen now. The drone has yawed 25 deg right
  // ahead of the matched keyframe: all thirty face within 45 deg of it, the corner's twenty not
  // within 45 deg of the matched keyframe (pairs as seen, to count only the window).
  const Route r = corner_route(350.0f, 300.0f);
  ControllerConfig c = cfg();
  c.pair_turned = false;
  c.compare_max_turn_from_match_deg = 45.0;
  const Scene now{{obj(300)}};
  VehicleState yawed_early;
  yawed_early.heading_rad = -deg_to_rad(25.0);
  const FunnelController fc(std::make_shared<const Route>(r), c, SimilarityConfig{}, CameraLens{});
  const double east = fc.image_theta(now, KeyframeIndex{0});
  REQUIRE(east < 0);
  REQUIRE(fc.image_theta(now, KeyframeIndex{10}) == 0.0);  // seen where the corner's keyframes saw it
  const ControlOutput out = fc.control(now, KeyframeIndex{0}, yawed_early);
  CHECK(out.funnel_keyframes == 10);
  CHECK(out.theta_funnel == Approx(east));
  c.compare_max_turn_from_match_deg = 0.0;  // off: the drone's heading alone admits all thirty
  const ControlOutput off = FunnelController(std::make_shared<const Route>(r), c, SimilarityConfig{}, CameraLens{})
                                .control(now, KeyframeIndex{0}, yawed_early);
  CHECK(off.funnel_keyframes == 30);
  CHECK(off.theta_funnel == Approx(east / 3));
}

TEST_CASE("a keyframe ahead taught facing another way pairs the view turned to its heading", "[funnel]") {
  // Both keyframes taught facing 30 deg left of the drone, a chair 120 px wide centred at u = 300
  // (856 px, f = 510 px). The chair seen now at u = 500 overlaps it as seen (boxes grown 3x), but
  // turned 30 deg left it would sit at u = 739-929: another chair. Only the matched keyframe,
  // taught facing about as the drone faces, pairs as seen.
  Route r;
  r.camera = {856, 480};
  for (int i = 0; i < 2; ++i)
    r.keyframes.push_back(test::keyframe(Scene{{obj(300, 120)}}, i * 0.2, std::numbers::pi / 6));
  FunnelController fc(std::make_shared<const Route>(r), cfg(), SimilarityConfig{}, CameraLens{});
  const Scene now{{obj(500, 120)}};
  int as_seen = 0, turned = 0;
  fc.image_theta(now, KeyframeIndex{1}, &as_seen);
  fc.image_theta(now, KeyframeIndex{1}, &turned, nullptr, 0.0);
  CHECK(as_seen == 1);
  CHECK(turned == 0);
  VehicleState vehicle;
  vehicle.heading_rad = 0.0;
  CHECK(fc.control(now, KeyframeIndex{0}, vehicle).funnel_keyframes == 1);  // the matched one alone
  ControllerConfig paper = cfg();
  paper.pair_turned = false;
  CHECK(FunnelController(std::make_shared<const Route>(r), paper, {}, {})
            .control(now, KeyframeIndex{0}, vehicle)
            .funnel_keyframes == 2);
}

TEST_CASE("the lateral offset is measured against the keyframe completed by its neighbours", "[funnel]") {
  // Two chairs 0.8 m apart, 2 m ahead; the matched keyframe missed the left one, its neighbours
  // saw both. Now 0.8 m right of the path: the one chair taught pairs as well with either in view.
  const test::Pinhole cam;
  const auto at = [&](double x) { return Detection{56, "chair", cam.project(x, 2.0, 56), 0.9f}; };
  Route r;
  r.camera = cam.size();
  for (int i = 0; i < 3; ++i)
    r.keyframes.push_back(test::keyframe(i == 1 ? Scene{{at(0.4)}} : Scene{{at(-0.4), at(0.4)}}, i * 0.2, 0.0));
  const auto route = std::make_shared<const Route>(r);
  const Scene now{{at(-1.2), at(-0.4)}};
  VehicleState vehicle;
  vehicle.heading_rad = 0.0;
  const ControlOutput completed =
      FunnelController(route, cfg(), {}, cam.lens()).control(now, KeyframeIndex{1}, vehicle);
  REQUIRE(completed.lateral.valid);
  CHECK(completed.lateral.right_m == Approx(0.8).margin(1e-3));
  ControllerConfig alone = cfg();
  alone.lateral_reference_keyframes = 0;
  CHECK_FALSE(FunnelController(route, alone, {}, cam.lens()).control(now, KeyframeIndex{1}, vehicle).lateral.valid);
  // A neighbour taught facing 10 degrees away does not complete it.
  r.keyframes[0].heading_rad = r.keyframes[2].heading_rad = deg_to_rad(10);
  const auto turned = std::make_shared<const Route>(r);
  CHECK_FALSE(FunnelController(turned, cfg(), {}, cam.lens()).control(now, KeyframeIndex{1}, vehicle).lateral.valid);
}

namespace {

// Ten keyframes 2 m short of two chairs 0.8 m apart (facing 0), and one experience of them that
// saw the right chair alone from the taught path (the left one gone), facing `seen_heading`.
std::shared_ptr<const Route> chairs_and_experience(const test::Pinhole& cam, std::optional<double> seen_heading) {
  const auto at = [&](double x) { return Detection{56, "chair", cam.project(x, 2.0, 56), 0.9f}; };
  Route r;
  r.camera = cam.size();
  Experience e;
  for (int i = 0; i < 10; ++i) {
    r.keyframes.push_back(test::keyframe(Scene{{at(-0.4), at(0.4)}}, i * 0.2, 0.0));
    e.keyframes.push_back(test::keyframe(Scene{{at(0.4)}}, 100 + i * 0.2, seen_heading));
  }
  r.experiences.push_back(e);
  return std::make_shared<const Route>(r);
}

// The answer at keyframe 5 facing as taught, the chair seen at (0.7, 2.0): 0.3 m left of the path.
ControlOutput one_chair_now(const test::Pinhole& cam, std::shared_ptr<const Route> route, const ControllerConfig& c,
                            int experience) {
  const Scene now{{Detection{56, "chair", cam.project(0.7, 2.0, 56), 0.9f}}};
  VehicleState vehicle;
  vehicle.heading_rad = 0.0;
  return FunnelController(std::move(route), c, {}, cam.lens()).control(now, KeyframeIndex{5}, vehicle, experience);
}

ControllerConfig from_experience() {
  ControllerConfig c = cfg();
  c.lateral_from_experience = true;  // the default, said here since these tests are about it
  return c;
}

}  // namespace

TEST_CASE("one chair where the teach saw two strafes by the experience that saw it alone", "[funnel]") {
  // Taken for the left chair the view says 1.1 m left, for the right one 0.3 m: no answer from
  // the teach. The experience saw one chair at 0.4: 0.4 - 0.7 = 0.3 m left of where it was.
  const test::Pinhole cam;
  const ControlOutput out = one_chair_now(cam, chairs_and_experience(cam, 0.0), from_experience(), 0);
  REQUIRE(out.lateral.valid);
  CHECK(out.lateral.right_m == Approx(-0.3).margin(1e-3));
  CHECK(out.lateral_experience == 0);
  CHECK(out.command.lateral == Approx(-0.3).margin(1e-3));  // left positive: right
}

TEST_CASE("without the key, or with the teach matched, one chair where the teach saw two does not strafe", "[funnel]") {
  const test::Pinhole cam;
  const auto route = chairs_and_experience(cam, 0.0);
  ControllerConfig teach_only = cfg();
  teach_only.lateral_from_experience = false;
  const ControlOutput off = one_chair_now(cam, route, teach_only, 0);
  CHECK_FALSE(off.lateral.valid);
  CHECK(off.lateral_experience == -1);
  CHECK(off.command.lateral == 0.0);
  CHECK_FALSE(one_chair_now(cam, route, from_experience(), -1).lateral.valid);
  CHECK_FALSE(one_chair_now(cam, route, from_experience(), 1).lateral.valid);  // no such experience
}

TEST_CASE("an experience keyframe seen with no heading gives no lateral offset", "[funnel]") {
  const test::Pinhole cam;
  CHECK_FALSE(one_chair_now(cam, chairs_and_experience(cam, std::nullopt), from_experience(), 0).lateral.valid);
}

TEST_CASE("the experience's offset is read against the heading it was seen with", "[funnel]") {
  // The experience faced 0.1 rad left of the teach from the taught path: the chair at world
  // (0.4, 2.0) sat at x = cos(0.1) 0.4 + sin(0.1) 2.0 in its camera. Now facing as taught, 0.3 m
  // left of the path: -0.3 cos(0.1) m to the right in the experience camera's frame (read as if
  // facing alike, -0.1 m).
  const test::Pinhole cam;
  const double b = 0.1;
  const double seen_x = std::cos(b) * 0.4 + std::sin(b) * 2.0, seen_z = -std::sin(b) * 0.4 + std::cos(b) * 2.0;
  auto r = *chairs_and_experience(cam, b);
  for (Keyframe& k : r.experiences[0].keyframes)
    k.scene = Scene{{Detection{56, "chair", cam.project(seen_x, seen_z, 56), 0.9f}}};
  const ControlOutput out = one_chair_now(cam, std::make_shared<const Route>(r), from_experience(), 0);
  REQUIRE(out.lateral.valid);
  CHECK(out.lateral.right_m == Approx(-0.3 * std::cos(b)).margin(1e-4));
}

TEST_CASE("one chair does not strafe by an experience that saw two chairs near there", "[funnel]") {
  // The experience's keyframe 0, within the look-alikes' reach (20 keyframes) of 5, saw both chairs.
  const test::Pinhole cam;
  auto r = *chairs_and_experience(cam, 0.0);
  r.experiences[0].keyframes[0].scene.objects.push_back(Detection{56, "chair", cam.project(-0.4, 2.0, 56), 0.9f});
  CHECK_FALSE(one_chair_now(cam, std::make_shared<const Route>(r), from_experience(), 0).lateral.valid);
}

TEST_CASE("a heading gate lets through headings within its limit, either way round", "[heading]") {
  const double deg = deg_to_rad(1);
  CHECK(faces_within(10 * deg, 50 * deg, 45.0));        // 40 deg apart
  CHECK_FALSE(faces_within(10 * deg, 60 * deg, 45.0));  // 50 deg apart
  CHECK_FALSE(faces_within(60 * deg, 10 * deg, 45.0));
  CHECK(faces_within(170 * deg, -170 * deg, 45.0));   // 20 deg apart across +-180
  CHECK(faces_within(std::nullopt, 90 * deg, 45.0));  // unknown: no gate
  CHECK(faces_within(0.0, std::numbers::pi, 0.0));    // limit 0: off
}
