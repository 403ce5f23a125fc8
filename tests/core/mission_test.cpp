#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "pinhole.hpp"
#include "semvtr/core/angles.hpp"
#include "semvtr/core/mission.hpp"
#include "synthetic.hpp"

using namespace semvtr;

namespace {

std::vector<Detection> objects(const Scene& s) { return s.objects; }

Config fast_config() {
  Config c;
  c.mission.keyframe_interval_s = 0.2;
  return c;
}

// A mission repeating the corridor taught over its first `keyframes` keyframes.
Mission repeating(const test::Corridor& corridor, int keyframes, const Config& config = fast_config()) {
  Mission m(config);
  m.start_repeat(std::make_shared<const Route>(corridor.teach(keyframes)));
  return m;
}

// Views of the 120-keyframe corridor from keyframe 100 to 118, one every 0.2 s; the next frame's number.
int approach_the_end(Mission& m, const test::Corridor& corridor, std::mt19937_64& rng) {
  int f = 0;
  for (double s = 100; s < 119; s += 1.0, ++f) m.observe(f * 0.2, objects(corridor.observe(s, rng)));
  return f;
}

// A centred box of class `cls`, half size `half` px, in an 856x480 image.
Detection centred(int cls, float half) {
  return Detection{cls, std::string(coco_class_name(cls)), {428 - half, 240 - half, 428 + half, 240 + half}, 0.9f};
}

constexpr int kTv = 62;

// Sixty keyframes, each with its own centred landmark (the funnel lane stays quiet) and a tv
// ahead of half size 20 + i px, growing as it comes nearer; the last one's tv at `last_tv_half`.
Route landmarks_and_a_growing_tv(float last_tv_half = 79.0f) {
  Route route;
  route.camera = {856, 480};
  for (int i = 0; i < 60; ++i)
    route.keyframes.push_back(
        test::keyframe(Scene{{centred(24 + i % 30, 30), centred(kTv, i == 59 ? last_tv_half : 20.0f + i)}}, i * 0.2));
  return route;
}

}  // namespace

TEST_CASE("teaching records one keyframe per interval and skips empty scenes", "[mission]") {
  TeachRecorder rec("r", {856, 480}, fast_config());
  std::vector<Detection> one = {{56, "chair", {0, 0, 10, 10}, 0.9f}};
  int made = 0;
  for (int f = 0; f < 30; ++f)  // 30 frames at 15 Hz = 2 s
    if (rec.observe(f / 15.0, f == 3 ? std::vector<Detection>{} : one)) ++made;
  CHECK(made == 10);
  CHECK(rec.route().keyframes.front().timestamp_s == 0.0);
}

TEST_CASE("each taught keyframe carries the path flown to it by the vehicle's own estimates", "[mission]") {
  Config c = fast_config();
  c.mission.odometer_turn_m_per_rad = 0.5;
  TeachRecorder rec("r", {856, 480}, c);
  std::vector<Detection> one = {{56, "chair", {0, 0, 10, 10}, 0.9f}};
  VehicleState v;
  v.v_world = WorldVelocity{0.3, 0.0};
  v.heading_rad = 0.0;
  for (int f = 0; f < 30; ++f) rec.observe(f / 15.0, one, v);  // 0.3 m/s for 2 s, no turn
  const auto& kf = rec.route().keyframes;
  REQUIRE(kf.size() == 10);
  for (const Keyframe& k : kf) CHECK(k.odometer_m.value_or(-1) == Approx(0.3 * k.timestamp_s).margin(1e-9));
}

TEST_CASE("a mission repeats a corridor to its end and finishes there", "[mission]") {
  const auto corridor = test::make_corridor(120, 17);
  Mission m = repeating(corridor, 120);
  std::mt19937_64 rng(5);
  double s = 10;
  bool localized_seen = false;
  for (int f = 0; f < 300 && m.state() != MissionState::finished; ++f) {
    const auto step = m.observe(f * 0.2, objects(corridor.observe(s, rng, 2.0, 0.9)));
    localized_seen = localized_seen || step.state == MissionState::repeating;
    s = std::min(s + 1.0, 119.0);
  }
  CHECK(localized_seen);
  REQUIRE(m.state() == MissionState::finished);
  CHECK(m.repeater()->progress() == 1.0);
  CHECK(m.observe(100.0, {}).command == VelocityCommand::hover());
}

TEST_CASE("a jump straight to a look-alike of the end does not finish the route", "[mission]") {
  const auto corridor = test::make_corridor(120, 17);
  Config c = fast_config();
  c.matcher.local_search = false;
  Mission m = repeating(corridor, 120, c);
  std::mt19937_64 rng(5);
  // Localized at 30..50, then the view is suddenly that of the end.
  int f = 0;
  for (; f < 20; ++f) m.observe(f * 0.2, objects(corridor.observe(30 + f, rng, 1.0)));
  REQUIRE(m.state() == MissionState::repeating);
  for (int k = 0; k < 6; ++k, ++f) m.observe(f * 0.2, objects(corridor.observe(119, rng, 1.0)));
  CHECK(m.state() != MissionState::finished);
}

TEST_CASE("stop aborts to hover", "[mission]") {
  const auto corridor = test::make_corridor(60, 2);
  Mission m = repeating(corridor, 60);
  m.stop();
  CHECK(m.state() == MissionState::aborted);
  CHECK(m.reason() == "stopped by the operator");
  CHECK(m.observe(1.0, {}).command == VelocityCommand::hover());
}

TEST_CASE("relocalizing rotates on the spot and gives up after the search timeout", "[mission]") {
  const auto corridor = test::make_corridor(60, 2);
  Config c = fast_config();
  c.mission.search_timeout_s = 5.0;
  Mission m = repeating(corridor, 60, c);
  auto step = m.observe(0.0, {});
  CHECK(step.command.forward == 0.0);
  CHECK(step.command.yaw_rate == c.controller.search_yaw);
  for (int f = 1; f <= 30; ++f) step = m.observe(f * 0.2, {});
  CHECK(m.state() == MissionState::aborted);
  CHECK(step.command == VelocityCommand::hover());
}

TEST_CASE("a lost localization stops forward flight once the grace time is over", "[mission]") {
  const auto corridor = test::make_corridor(200, 23);
  Config c = fast_config();
  Mission m = repeating(corridor, 200, c);
  std::mt19937_64 rng(1);
  int f = 0;
  for (; f < 15; ++f) m.observe(f * 0.2, objects(corridor.observe(20 + f, rng, 1.0)));
  REQUIRE(m.state() == MissionState::repeating);
  // Nothing seen for a whole window (2 s) plus the grace time (1 s) and one more second.
  Mission::Step step;
  for (int k = 0; k < 20; ++k, ++f) step = m.observe(f * 0.2, {});
  CHECK(m.state() == MissionState::relocalizing);
  CHECK(step.command.forward == 0.0);
}

TEST_CASE("lost on the way, the drone first faces where the route went on, then searches all round", "[mission]") {
  const auto corridor = test::make_corridor(200, 23);
  Route route = corridor.teach(200);
  for (std::size_t i = 0; i < route.keyframes.size(); ++i)
    route.keyframes[i].heading_rad = i < 100 ? 0.0 : std::numbers::pi / 2;
  Config c = fast_config();            // grace 1 s, recovery 6 s, 10 keyframes ahead, gain 0.6
  c.mission.compass_bias.max_deg = 0;  // the corridor's boxes are no camera's view: no compass evidence
  Mission m(c);
  m.start_repeat(std::make_shared<const Route>(std::move(route)));
  std::mt19937_64 rng(1);
  const VehicleState east{{}, 0.0, {}, {}}, north{{}, std::numbers::pi / 2, {}, {}};
  int f = 0;
  for (; f < 15; ++f) m.observe(f * 0.2, objects(corridor.observe(78 + f, rng, 1.0)), east);
  REQUIRE(m.state() == MissionState::repeating);
  // Nothing seen: the matcher gives up within a window, the mission after the grace time.
  Mission::Step step;
  for (int k = 0; k < 25 && m.state() == MissionState::repeating; ++k) step = m.observe(++f * 0.2, {}, east);
  REQUIRE(m.state() == MissionState::relocalizing);
  const double lost_at = f * 0.2 - c.mission.lost_timeout_s;
  // Last matched about 92: keyframe 102 was taught facing north, 90 deg to the left.
  CHECK(step.command.yaw_rate == Approx(c.controller.max_yaw));  // 0.6 * pi / 2 clamped
  CHECK(step.command.forward == 0.0);
  CHECK(m.observe(++f * 0.2, {}, north).command == VelocityCommand::hover());  // facing it: look
  // Once the recovery time is over, the search turns all round.
  while (f * 0.2 <= lost_at + c.mission.lost_timeout_s + c.mission.recover_s + 0.2)
    step = m.observe(++f * 0.2, {}, north);
  CHECK(step.command.yaw_rate == c.controller.search_yaw);
}

TEST_CASE("a repeat first faces the way the route was taught from its start, then searches all round", "[mission]") {
  const auto corridor = test::make_corridor(60, 2);
  Route route = corridor.teach(60);
  for (auto& k : route.keyframes) k.heading_rad = std::numbers::pi / 2;  // taught facing north
  Config c = fast_config();                                              // recovery 6 s, gain 0.6
  Mission m(c);
  m.start_repeat(std::make_shared<const Route>(route));
  const VehicleState east{{}, 0.0, {}, {}}, north{{}, std::numbers::pi / 2, {}, {}};
  // Facing east, 90 deg right of it: turn left at 0.6 * pi / 2, clamped to max_yaw.
  CHECK(m.observe(0.0, {}, east).command.yaw_rate == Approx(c.controller.max_yaw));
  CHECK(m.observe(0.2, {}, north).command == VelocityCommand::hover());  // facing it: look
  Mission::Step step;
  for (int f = 2; f * 0.2 <= c.mission.recover_s + 0.2; ++f) step = m.observe(f * 0.2, {}, north);
  CHECK(step.command.yaw_rate == c.controller.search_yaw);
  // Off: the search turns all round from the start.
  c.mission.recover_at_start = false;
  Mission off(c);
  off.start_repeat(std::make_shared<const Route>(route));
  CHECK(off.observe(0.0, {}, east).command.yaw_rate == c.controller.search_yaw);
}

TEST_CASE("while it turns to face the route at the start, what it sees is not matched", "[mission]") {
  // A drone turning on the spot looks like one flying a corner of the route.
  const auto corridor = test::make_corridor(60, 2);
  Route route = corridor.teach(60);
  for (auto& k : route.keyframes) k.heading_rad = std::numbers::pi / 2;  // taught facing north
  std::mt19937_64 rng(3);
  const auto view = objects(corridor.observe(5, rng));
  const auto matched_while = [&](double heading_rad, double settle_deg) {
    Config c = fast_config();
    c.mission.start_settle_deg = settle_deg;
    Mission m(c);
    m.start_repeat(std::make_shared<const Route>(route));
    return m.observe(0.0, view, VehicleState{{}, heading_rad, {}, {}}).repeat->observation;
  };
  CHECK_FALSE(matched_while(0.0, 20.0));                   // 90 deg to turn
  CHECK(matched_while(std::numbers::pi / 2 - 0.3, 20.0));  // 17 deg: it looks
  CHECK(matched_while(0.0, 0.0));                          // off: it looks while it turns
}

TEST_CASE("while it searches, the drone commands against its own drift", "[mission]") {
  const auto corridor = test::make_corridor(60, 2);
  Config c = fast_config();  // hold gain 1 command per m/s
  Mission m = repeating(corridor, 60, c);
  // Facing north (heading pi/2), drifting 0.02 m/s east and 0.01 m/s north: east is its right.
  VehicleState drifting{{}, std::numbers::pi / 2, {}, WorldVelocity{0.02, 0.01}};
  const auto step = m.observe(0.0, {}, drifting);
  CHECK(step.command.forward == Approx(-0.01).margin(1e-9));
  CHECK(step.command.lateral == Approx(0.02).margin(1e-9));  // left positive: back to the west
  c.mission.search_hold_gain = 0.0;
  Mission off = repeating(corridor, 60, c);
  CHECK(off.observe(0.0, {}, drifting).command.lateral == 0.0);
}

TEST_CASE("while it searches, the drone commands back to where the search began", "[mission]") {
  const auto corridor = test::make_corridor(60, 2);
  Config c = fast_config();  // 1 command per m/s, 3 m/s per metre moved
  Mission m = repeating(corridor, 60, c);
  const VehicleState drifting{{}, std::numbers::pi / 2, {}, WorldVelocity{0.02, 0.0}};  // north-facing, going east
  m.observe(0.0, {}, drifting);
  // 0.5 s later it is 0.01 m east: against 0.02 m/s and 3 * 0.01 m, west (its left) at 0.05.
  const auto step = m.observe(0.5, {}, drifting);
  CHECK(step.command.lateral == Approx(0.05).margin(1e-9));
  CHECK(step.command.forward == Approx(0.0).margin(1e-9));
  c.mission.search_hold_position_gain = 0.0;
  Mission damped = repeating(corridor, 60, c);
  damped.observe(0.0, {}, drifting);
  CHECK(damped.observe(0.5, {}, drifting).command.lateral == Approx(0.02).margin(1e-9));
}

TEST_CASE("teach and repeat cannot start while another mission runs", "[mission]") {
  Mission m;
  m.start_teach("a", {856, 480});
  CHECK_THROWS(m.start_teach("b", {856, 480}));
  const Route r = m.finish_teach();
  CHECK(r.name == "a");
  CHECK(m.state() == MissionState::idle);
}

TEST_CASE("the end waits until the last keyframe's objects have their taught size", "[mission]") {
  const auto corridor = test::make_corridor(120, 17);
  Mission m = repeating(corridor, 120);
  std::mt19937_64 rng(5);
  int f = approach_the_end(m, corridor, rng);
  REQUIRE(m.state() == MissionState::repeating);
  // The end's view, every box shrunk to 0.8 about its centre: not there yet (0.8 < 0.95).
  Scene end = corridor.observe(119, rng);
  Scene smaller = end;
  for (auto& d : smaller.objects) d.box = d.box.scaled(0.8f);
  for (int k = 0; k < 10; ++k, ++f) m.observe(f * 0.2, objects(smaller));
  CHECK(m.state() == MissionState::repeating);
  // At the taught size: it stops flying forward, and finishes after end_confirm_frames and
  // end_scale_frames observations.
  Mission::Step step = m.observe(f * 0.2, objects(end));
  CHECK(step.command.forward == 0.0);
  for (int k = 0; k < 6 && m.state() != MissionState::finished; ++k) step = m.observe(++f * 0.2, objects(end));
  CHECK(m.state() == MissionState::finished);
}

TEST_CASE("with a window, the end's size need not show in every observation in a row", "[mission]") {
  const auto corridor = test::make_corridor(120, 17);
  std::mt19937_64 rng(5);
  const Scene end = corridor.observe(119, rng);
  Scene smaller = end;
  for (auto& d : smaller.objects) d.box = d.box.scaled(0.8f);
  // Every other view at the taught size (a sparse view whose one other pair reads small).
  const auto alternating = [&](int window) {
    Config c = fast_config();
    c.mission.end_scale_window = window;
    Mission m = repeating(corridor, 120, c);
    std::mt19937_64 approach_rng(5);
    int f = approach_the_end(m, corridor, approach_rng);
    for (int k = 0; k < 12 && m.state() != MissionState::finished; ++k, ++f)
      m.observe(f * 0.2, objects(k % 2 == 0 ? end : smaller));
    return m.state();
  };
  CHECK(alternating(3) == MissionState::repeating);  // 3 of the last 3: never
  CHECK(alternating(5) == MissionState::finished);   // 3 of the last 5 (the default)
}

TEST_CASE("a view that misses the end's objects keeps the drone holding at the end", "[mission]") {
  const auto corridor = test::make_corridor(120, 17);
  Mission m = repeating(corridor, 120);
  std::mt19937_64 rng(5);
  int f = approach_the_end(m, corridor, rng);
  const Scene end = corridor.observe(119, rng);
  REQUIRE(m.observe(f * 0.2, objects(end)).command.forward == 0.0);
  // The network misses everything for a frame: no size to measure, not a smaller one.
  const Mission::Step missed = m.observe(++f * 0.2, {});
  REQUIRE(missed.repeat);
  CHECK(missed.repeat->localized);
  CHECK(missed.command.forward == 0.0);
  // The end's objects again: the end confirms as if the frame had not been missed.
  for (int k = 0; k < 6 && m.state() != MissionState::finished; ++k) m.observe(++f * 0.2, objects(end));
  CHECK(m.state() == MissionState::finished);
}

TEST_CASE("matched short of the end with its objects at their taught size, the drone stops flying forward",
          "[mission]") {
  // Sixty keyframes: each its own landmark (all centred, so the funnel lane is quiet) and a tv
  // ahead that grows as it comes nearer. The view of keyframe 30 with the tv as large as at the
  // end: the matcher still says 30, and the drone flew on past the end; now it holds.
  const Route route = landmarks_and_a_growing_tv();
  const auto forward_at_30 = [&](int hold_keyframes) {
    Config c = fast_config();
    c.mission.end_hold_keyframes = hold_keyframes;
    Mission m(c);
    m.start_repeat(std::make_shared<const Route>(route));
    Mission::Step step;
    for (int i = 20; i <= 30; ++i)
      step = m.observe((i - 20) * 0.2, route.keyframes[static_cast<std::size_t>(i)].scene.objects);
    REQUIRE(step.state == MissionState::repeating);
    auto view = route.keyframes[30].scene.objects;
    view[1] = centred(kTv, 20.0f + 59);
    for (int k = 0; k < 3; ++k) step = m.observe((11 + k) * 0.2, view);
    REQUIRE(step.repeat);
    CHECK(step.repeat->keyframe->value < 45);
    return step.command.forward;
  };
  CHECK(forward_at_30(0) > 0);      // only the end zone (the last 3 keyframes) holds
  CHECK(forward_at_30(50) == 0.0);  // within 50 keyframes of the end
}

TEST_CASE("one jittered box in the last keyframe does not end the route short of the end", "[mission]") {
  // Sixty keyframes, each its own centred landmark, and a tv ahead growing keyframe by keyframe
  // (half size 20 + i px), but the last keyframe's tv box came out at half 60 instead of 79.
  // Short of the end, the drone sees the tv at half 62: against that one box it looks taught.
  const Route route = landmarks_and_a_growing_tv(60.0f);
  const auto state_after = [&](int reference_keyframes, float tv_half) {
    Config c = fast_config();
    c.mission.end_reference_keyframes = reference_keyframes;
    Mission m(c);
    m.start_repeat(std::make_shared<const Route>(route));
    int f = 0;
    for (int i = 40; i < 59; ++i, ++f) m.observe(f * 0.2, route.keyframes[static_cast<std::size_t>(i)].scene.objects);
    const std::vector<Detection> view{centred(24 + 59 % 30, 30), centred(kTv, tv_half)};
    for (int k = 0; k < 10 && m.state() == MissionState::repeating; ++k, ++f) m.observe(f * 0.2, view);
    return m.state();
  };
  CHECK(state_after(1, 62) == MissionState::finished);   // the last keyframe's box alone: too early
  CHECK(state_after(5, 62) == MissionState::repeating);  // the median of the last five: half 76
  CHECK(state_after(5, 78) == MissionState::finished);   // at the end it finishes
}

namespace {

// Sixty keyframes facing one way, each with its own landmark 1 m beyond two chairs 0.4 m either
// side of the path, all nearer keyframe by keyframe; view(i, right_m) is keyframe i's view from
// right_m to the right of it; with far_tv, a tv 2 m beyond the chairs too.
struct ChairsAhead {
  test::Pinhole cam;
  bool far_tv = false;
  Route route;
  explicit ChairsAhead(bool with_far_tv = false) : far_tv(with_far_tv) {
    route.camera = cam.size();
    for (int i = 0; i < 60; ++i) route.keyframes.push_back(test::keyframe(Scene{view(i, 0.0)}, i * 0.2, 0.0));
  }
  Detection chair(double x, double z) const { return Detection{56, "chair", cam.project(x, z, 56), 0.9f}; }
  std::vector<Detection> view(int i, double right_m) const {
    const double z = 2.0 + 0.05 * (59 - i);
    const int cls = 24 + i % 30;
    std::vector<Detection> seen{
        {cls, "", cam.project(-right_m, z + 1, cls), 0.9f}, chair(-0.4 - right_m, z), chair(0.4 - right_m, z)};
    if (far_tv) seen.push_back({62, "tv", cam.project(0.3 - right_m, z + 2, 62), 0.9f});
    return seen;
  }
  Config config() const {
    Config c = fast_config();
    c.lens = cam.lens();
    return c;
  }
  // With couch, the right chair made a couch in the teach and the views: no look-alikes.
  std::vector<Detection> couch_right(std::vector<Detection> seen) const {
    for (auto& d : seen)
      if (d.class_id == 56 && d.box.center_x() > cam.width_px / 2) d.class_id = 57;
    return seen;
  }
  Route taught(bool couch) const {
    Route r = route;
    if (couch)
      for (auto& k : r.keyframes) k.scene.objects = couch_right(k.scene.objects);
    return r;
  }
  std::vector<Detection> seen(int i, bool couch) const { return couch ? couch_right(view(i, 0.0)) : view(i, 0.0); }
};

}  // namespace

TEST_CASE("the end does not count while the view puts the drone beside the path", "[mission]") {
  // At the end the chairs are seen from 0.6 m to the right: their size is as taught, but the
  // lateral offset is 0.6 m.
  const ChairsAhead chairs;
  const auto& route = chairs.route;
  const auto view = [&](int i, double right_m) { return chairs.view(i, right_m); };
  Config c = chairs.config();
  VehicleState vehicle;
  vehicle.heading_rad = 0.0;
  const auto end_from = [&](double right_m) {
    Mission m(c);
    m.start_repeat(std::make_shared<const Route>(route));
    int f = 0;
    for (int i = 40; i < 59; ++i, ++f) m.observe(f * 0.2, view(i, 0.0), vehicle);
    REQUIRE(m.state() == MissionState::repeating);
    Mission::Step step;
    for (int k = 0; k < 12 && m.state() == MissionState::repeating; ++k, ++f)
      step = m.observe(f * 0.2, view(59, right_m), vehicle);
    return step;
  };
  const auto beside = end_from(0.6);
  CHECK(beside.state == MissionState::repeating);
  REQUIRE(beside.repeat);
  CHECK(beside.repeat->control.lateral.right_m == Approx(0.6).margin(0.01));
  CHECK(end_from(0.0).state == MissionState::finished);
  c.mission.end_max_lateral_m = 0;  // off: the size alone ends it
  CHECK(end_from(0.6).state == MissionState::finished);
}

TEST_CASE("where the end has look-alikes the end counts only with a lateral estimate", "[mission]") {
  // The end's two chairs are look-alikes. A vehicle that reports no heading gets no lateral
  // estimate; at the end's size it ends the route only with the option off, or with the right
  // chair made a couch (no look-alikes).
  const ChairsAhead chairs;
  const auto state_at_end = [&](const Config& c, bool couch, std::optional<double> heading) {
    const Route route = chairs.taught(couch);
    const auto view = [&](int i) { return chairs.seen(i, couch); };
    VehicleState vehicle;
    vehicle.heading_rad = heading;
    Mission m(c);
    m.start_repeat(std::make_shared<const Route>(route));
    int f = 0;
    for (int i = 40; i < 59; ++i, ++f) m.observe(f * 0.2, view(i), vehicle);
    for (int k = 0; k < 12 && m.state() == MissionState::repeating; ++k, ++f) m.observe(f * 0.2, view(59), vehicle);
    return m.state();
  };
  Config c = chairs.config();
  c.mission.end_lateral_at_look_alikes = true;
  CHECK(state_at_end(c, false, std::nullopt) == MissionState::repeating);
  CHECK(state_at_end(c, false, 0.0) == MissionState::finished);
  CHECK(state_at_end(c, true, std::nullopt) == MissionState::finished);
  c.mission.end_lateral_at_look_alikes = false;
  CHECK(state_at_end(c, false, std::nullopt) == MissionState::finished);
}

TEST_CASE("where the end has look-alikes its size must show in more observations", "[mission]") {
  // The end's two chairs are look-alikes (two of one class in its keyframes). At the end the views
  // read the size alternately as taught and at 0.8 (a look-alike pair short of it): 3 of the last
  // 5 readings end the route, 5 of the last 7 (two more of a window two longer) never do, and 5 at
  // the taught size in a row do. With the right chair a couch (no look-alikes) the extra is not asked.
  const ChairsAhead chairs;
  const auto smaller = [](std::vector<Detection> seen) {
    for (auto& d : seen) d.box = d.box.scaled(0.8f);
    return seen;
  };
  // Observations at the end until the route finishes (-1: not within 12); `at_size(k)` says
  // whether the k-th view shows the end's size.
  const auto views_to_the_end = [&](int extra, bool couch, auto at_size) {
    const Route route = chairs.taught(couch);
    const auto view = [&](int i) { return chairs.seen(i, couch); };
    Config c = chairs.config();
    c.mission.end_look_alike_extra_frames = extra;
    c.mission.end_reference_keyframes = 1;  // the last keyframe's boxes: view 56 reads 2 / 2.15, short of 0.95
    VehicleState vehicle;
    vehicle.heading_rad = 0.0;
    Mission m(c);
    m.start_repeat(std::make_shared<const Route>(route));
    int f = 0;
    for (int i = 40; i < 57; ++i, ++f) m.observe(f * 0.2, view(i), vehicle);
    REQUIRE(m.state() == MissionState::repeating);
    for (int k = 0; k < 12; ++k, ++f) {
      const auto step = m.observe(f * 0.2, at_size(k) ? view(59) : smaller(view(59)), vehicle);
      REQUIRE(step.repeat);
      if (step.repeat->end_scale) CHECK(*step.repeat->end_scale == Approx(at_size(k) ? 1.0 : 0.8).margin(0.01));
      if (step.state == MissionState::finished) return k + 1;
    }
    return -1;
  };
  const auto alternating = [](int k) { return k % 2 == 0; };
  const auto always = [](int) { return true; };
  CHECK(views_to_the_end(0, false, alternating) == 5);   // at size in views 1, 3, 5: 3 of 5
  CHECK(views_to_the_end(2, false, alternating) == -1);  // at most 4 of any 7
  CHECK(views_to_the_end(2, false, always) == 5);        // 5 of 5 (and 5 in the end zone)
  CHECK(views_to_the_end(2, true, alternating) == 5);    // no look-alikes: 3 of 5 as before
}

TEST_CASE("a taught stretch with keyframes far apart is reported blind", "[mission]") {
  // Keyframes every 0.2 s, then 1, 2.5 and 1.5 s apart with one quick pair between (a false
  // detection), then every 0.2 s again: blind from 4 s to 9.2 s after keyframe 20.
  Route route;
  const auto add = [&](double t) { route.keyframes.push_back(test::keyframe(Scene{}, t)); };
  for (int i = 0; i <= 20; ++i) add(0.2 * i);
  for (double t : {5.0, 7.5, 7.7, 9.2}) add(t);
  for (int i = 1; i <= 10; ++i) add(9.2 + 0.2 * i);
  MissionConfig config;
  config.keyframe_interval_s = 0.2;  // gaps over 3 x 0.2 s
  const auto blind = blind_stretches(route, config);
  REQUIRE(blind.size() == 1);
  CHECK(blind[0].after.value == 20);
  CHECK(blind[0].from_s == Approx(4.0));
  CHECK(blind[0].to_s == Approx(9.2));
  config.blind_min_s = 6.0;  // 5.2 s is shorter
  CHECK(blind_stretches(route, config).empty());
}

TEST_CASE("an aborted teach hands over what was recorded and says why", "[mission]") {
  Mission m(fast_config());
  m.start_teach("a", {856, 480});
  const std::vector<Detection> one = {{56, "chair", {0, 0, 10, 10}, 0.9f}};
  for (int f = 0; f < 3; ++f) m.observe(f * 0.2, one);
  const Route r = m.abort_teach("cannot write keyframe 3: disk full");
  CHECK(r.keyframes.size() == 3);
  CHECK(m.state() == MissionState::aborted);
  CHECK(m.reason() == "cannot write keyframe 3: disk full");
  CHECK_THROWS(m.abort_teach("again"));
}

namespace {

// The corridor taught with the detector blind for `blind_s` after keyframe 100: the keyframes
// after it come that much later.
std::shared_ptr<const Route> corridor_with_blind_stretch(const test::Corridor& corridor, double blind_s) {
  Route route = corridor.teach(200);
  for (std::size_t i = 101; i < route.keyframes.size(); ++i) route.keyframes[i].timestamp_s += blind_s;
  return std::make_shared<const Route>(std::move(route));
}

// Repeats from keyframe `from` to 100 with the view, then sees nothing; returns how long after the
// last view the mission still repeated (followed the route) before it began to search.
double repeated_blind_for(const Config& c, int from) {
  const auto corridor = test::make_corridor(200, 23);
  Mission m(c);
  m.start_repeat(corridor_with_blind_stretch(corridor, 6.0));
  std::mt19937_64 rng(3);
  int f = 0;
  for (int s = from; s <= 100; ++s, ++f) m.observe(f * 0.2, objects(corridor.observe(s, rng, 1.0)));
  REQUIRE(m.state() == MissionState::repeating);
  const double last_view = (f - 1) * 0.2;
  while (m.state() == MissionState::repeating && f < 200) {
    const auto step = m.observe(f * 0.2, {});
    if (step.state == MissionState::repeating) CHECK(step.command.forward > 0.0);
    ++f;
  }
  return (f - 1) * 0.2 - last_view;
}

}  // namespace

TEST_CASE("on a track into a stretch the teach saw nothing on, a repeat follows the route 1.5 times as long",
          "[mission]") {
  Config c = fast_config();
  c.mission.bridge_factor = 1.5;                     // 1.5 x the 6 s the teach took, at most 12 s
  const double bridged = repeated_blind_for(c, 70);  // 6 s of track before it
  c.mission.bridge_factor = 0;
  const double plain = repeated_blind_for(c, 70);
  // Plain: the matcher's window (2 s) and the grace time (1 s); bridged: 9 s from the last fix.
  CHECK(plain <= 3.4);
  CHECK(bridged >= 9.0);
  CHECK(bridged <= 9.0 + 2.0 + 0.4);
}

TEST_CASE("just relocalized next to a blind stretch, a repeat searches as anywhere else", "[mission]") {
  Config c = fast_config();  // the track must be 3 s old; this one is under 2 s
  c.mission.bridge_factor = 1.5;
  CHECK(repeated_blind_for(c, 88) <= 3.4);
}

TEST_CASE("a compass that disagrees with the teach's is learnt from the views, not flown as an offset", "[mission]") {
  // Flown on the taught path facing as taught, but the compass reads 3 degrees to the left: each
  // object's lateral answer is off by 3 degrees times its depth (chairs 2 m, the tv 4 m away).
  const ChairsAhead chairs(true);
  VehicleState vehicle;
  vehicle.heading_rad = deg_to_rad(3.0);
  const auto lateral_at_the_end = [&](Config c) {
    c.mission.compass_bias.min_weight_m2 = 5.0;  // four views' worth of depth spread
    Mission m(c);
    m.start_repeat(std::make_shared<const Route>(chairs.route));
    Mission::Step step;
    for (int i = 40, f = 0; i < 58; ++i, ++f) step = m.observe(f * 0.2, chairs.view(i, 0.0), vehicle);
    REQUIRE(m.state() == MissionState::repeating);
    REQUIRE(step.repeat);
    REQUIRE(step.repeat->control.lateral.valid);
    return step.repeat->control.lateral.right_m;
  };
  Config learning = chairs.config();
  CHECK(lateral_at_the_end(learning) == Approx(0.0).margin(0.01));
  Config off = chairs.config();
  off.mission.compass_bias.max_deg = 0;
  // Off: the inverse-squared-depth mean of the answers, 3 degrees times about 2.5 m.
  CHECK(lateral_at_the_end(off) == Approx(0.13).margin(0.015));
}

TEST_CASE("each repeat step reports the compass bias it takes off the heading", "[mission]") {
  // The same flight as above: the compass reads 3 degrees to the left of the teach's.
  const ChairsAhead chairs(true);
  VehicleState vehicle;
  vehicle.heading_rad = deg_to_rad(3.0);
  Config c = chairs.config();
  c.mission.compass_bias.min_weight_m2 = 5.0;
  Mission m(c);
  m.start_repeat(std::make_shared<const Route>(chairs.route));
  Mission::Step first = m.observe(0.0, chairs.view(40, 0.0), vehicle), step = first;
  for (int i = 41, f = 1; i < 58; ++i, ++f) step = m.observe(f * 0.2, chairs.view(i, 0.0), vehicle);
  REQUIRE(first.repeat);
  REQUIRE(step.repeat);
  CHECK(first.repeat->compass_bias_rad == 0.0);  // nothing learnt before the first view
  CHECK(rad_to_deg(step.repeat->compass_bias_rad) == Approx(3.0).margin(0.1));
}

TEST_CASE("with the end's size trend, the path flown reaches the end after the views go blind", "[mission]") {
  const auto corridor = test::make_corridor(120, 17);
  // The last five keyframes taught alike, so that the end's size reference is the last one's boxes.
  Route route = corridor.teach(120);
  for (std::size_t i = 115; i < 119; ++i) route.keyframes[i].scene = route.keyframes[119].scene;
  const auto taught = std::make_shared<const Route>(std::move(route));
  const Scene& end = taught->keyframes.back().scene;
  // Blind views flown until the route finishes (-1: not within 5).
  const auto blind_views_to_the_end = [&](bool trend) {
    Config c = fast_config();
    c.mission.end_trend.enabled = trend;
    Mission m(c);
    m.start_repeat(taught);
    std::mt19937_64 rng(5);
    int f = approach_the_end(m, corridor, rng);
    VehicleState v;
    v.v_world = WorldVelocity{0.5, 0.0};  // 0.1 m a view
    // The end's objects growing as 1/ratio = 1.32 - 0.5 * path (0.76 .. 0.89 of their taught
    // size over 0.4 m): the line reaches 1 at 0.64 m.
    for (int k = 0; k < 5; ++k, ++f) {
      Scene s = end;
      for (auto& d : s.objects) d.box = d.box.scaled(static_cast<float>(1.0 / (1.32 - 0.05 * k)));
      const auto step = m.observe(f * 0.2, objects(s), v);
      REQUIRE(step.repeat);
      CHECK(step.repeat->end_scale.value_or(0) == Approx(1.0 / (1.32 - 0.05 * k)).epsilon(0.01));
    }
    REQUIRE(m.state() == MissionState::repeating);
    for (int k = 1; k <= 5; ++k, ++f)
      if (m.observe(f * 0.2, {}, v).state == MissionState::finished) return k;
    return -1;
  };
  CHECK(blind_views_to_the_end(false) == -1);
  CHECK(blind_views_to_the_end(true) == 3);  // blind at 0.5 and 0.6 m: short of it; at 0.7 m: past
}
