#include <algorithm>
#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "semvtr/core/angles.hpp"
#include "semvtr/core/coco.hpp"
#include "semvtr/drone/simulator.hpp"
#include "semvtr/drone/world.hpp"

using namespace semvtr;

namespace {

constexpr double kPi = std::numbers::pi;

WorldObject make_object(std::string id, std::string cls, Point3 position, Point3 size, double yaw_deg = 0,
                        double detectability = 1) {
  WorldObject o;
  o.id = std::move(id);
  o.class_name = std::move(cls);
  o.class_id = *coco_class_id(o.class_name);
  o.position = position;
  o.size = size;
  o.yaw_deg = yaw_deg;
  o.detectability = detectability;
  return o;
}

// An open room with one chair 2 m in front of a drone at (2, 3, 1) facing east.
World chair_world() {
  World w = default_world();
  w.walls.clear();
  w.objects = {make_object("chair", "chair", {4.0, 3.0, 0.0}, {0.5, 0.5, 0.9}, 0, 0.9)};
  w.detector.false_positives_per_frame = 0;
  w.detector.confusions.clear();
  return w;
}
const Pose kChairView{2.0, 3.0, 1.0, 0.0};

// Only the pinhole maths: every detection exact and certain.
World exact_world(std::vector<WorldObject> objects, double pitch_deg) {
  World w = default_world();
  w.arena.min = {-1, -5};
  w.arena.max = {10, 5};
  w.walls.clear();
  w.objects = std::move(objects);
  w.camera.pitch_deg = pitch_deg;
  auto& d = w.detector;
  d.recall = 1, d.bbox_sigma = 0, d.false_positives_per_frame = 0, d.min_box_px = 0, d.min_visible_fraction = 0;
  d.confusions.clear();
  return w;
}

Simulator hovering(World world, const Pose& at, std::uint64_t seed = 1) {
  Simulator sim(std::move(world), seed);
  sim.reset(at, FlyingState::hovering);
  return sim;
}

// The true velocity (world frame) under `command`, from the pose a tenth of a millisecond later.
Point2 true_velocity(const Simulator& sim, const VelocityCommand& command) {
  Simulator probe = sim;
  constexpr double h = 1e-4;
  probe.step(command, h);
  return {(probe.pose().x - sim.pose().x) / h, (probe.pose().y - sim.pose().y) / h};
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace

TEST_CASE("a seed replays a trial exactly, another seed does not", "[simulator]") {
  const auto run = [](std::uint64_t seed) {
    Simulator sim = hovering(default_world(), {2.5, 1.5, 1.5, kPi / 2}, seed);
    std::vector<Pose> poses;
    std::vector<std::vector<Detection>> detections;
    for (int i = 0; i < 1000; ++i) {
      const double t = i / 15.0;
      sim.step({0.05 * std::sin(0.3 * t), 0.05 * std::cos(0.2 * t), 0, 0.2 * std::sin(0.1 * t)}, 1 / 15.0);
      poses.push_back(sim.pose());
      detections.push_back(sim.detect());
    }
    return std::pair{poses, detections};
  };
  const auto a = run(42), b = run(42), c = run(43);
  CHECK(a.first == b.first);
  CHECK(a.second == b.second);
  CHECK(a.first != c.first);
  CHECK(a.second != c.second);
}

TEST_CASE("a fully visible object is detected with probability recall * detectability", "[simulator][detector]") {
  Simulator sim = hovering(chair_world(), kChairView);
  REQUIRE(sim.view_of(sim.world().objects[0]).visible_fraction == 1.0);
  const int frames = 4000;
  int hits = 0;
  for (int i = 0; i < frames; ++i) hits += static_cast<int>(sim.detect().size());
  CHECK(hits / double(frames) == Approx(0.92 * 0.9).margin(0.03));
}

TEST_CASE("class_recall lowers the detection rate of its class", "[simulator][detector]") {
  World w = chair_world();
  w.detector.class_recall["chair"] = 0.5;
  Simulator sim = hovering(w, kChairView);
  int hits = 0;
  for (int i = 0; i < 4000; ++i) hits += static_cast<int>(sim.detect().size());
  CHECK(hits / 4000.0 == Approx(0.92 * 0.9 * 0.5).margin(0.03));
}

TEST_CASE("box edges move by Gaussian noise of bbox_sigma times the box size", "[simulator][detector]") {
  Simulator sim = hovering(chair_world(), kChairView);
  const Box truth = sim.view_of(sim.world().objects[0]).box;
  std::vector<double> left, right, top, bottom, confidence;
  for (int i = 0; i < 4000; ++i)
    for (const auto& d : sim.detect()) {
      left.push_back(d.box.x1 - truth.x1), right.push_back(d.box.x2 - truth.x2);
      top.push_back(d.box.y1 - truth.y1), bottom.push_back(d.box.y2 - truth.y2);
      confidence.push_back(d.confidence);
      CHECK(d.confidence >= 0.05f);
      CHECK(d.confidence <= 1.0f);
    }
  const double sigma = sim.world().detector.bbox_sigma;
  CHECK(stddev(left) == Approx(sigma * truth.width()).epsilon(0.06));
  CHECK(stddev(right) == Approx(sigma * truth.width()).epsilon(0.06));
  CHECK(stddev(top) == Approx(sigma * truth.height()).epsilon(0.06));
  CHECK(stddev(bottom) == Approx(sigma * truth.height()).epsilon(0.06));
  CHECK(mean(left) == Approx(0).margin(0.1 * sigma * truth.width()));
  CHECK(mean(confidence) == Approx(0.78).margin(0.01));
}

TEST_CASE("false positives arrive at the world's mean rate with world classes and sizes", "[simulator][detector]") {
  World w = chair_world();
  w.objects.push_back(make_object("tv", "tv", {8.0, -4.0, 0.0}, {0.9, 0.1, 0.5}));
  w.detector.recall = 0;  // only false positives remain
  w.detector.false_positives_per_frame = 0.5;
  Simulator sim = hovering(w, kChairView);
  const int frames = 4000;
  int count = 0;
  for (int i = 0; i < frames; ++i)
    for (const auto& d : sim.detect()) {
      ++count;
      CHECK((d.class_name == "chair" || d.class_name == "tv"));
      CHECK(d.class_id == *coco_class_id(d.class_name));
      CHECK(d.box.width() >= 0.02f * 856 - 0.01f);
      CHECK(d.box.width() <= 0.25f * 856 + 0.01f);
      CHECK(d.box.x1 >= 0);
      CHECK(d.box.y2 <= 480);
    }
  CHECK(count / double(frames) == Approx(0.5).margin(0.04));
}

TEST_CASE("a confusion reports its class as another with its probability", "[simulator][detector]") {
  World w = chair_world();
  w.detector.confusions = {{"chair", "couch", 0.2}};
  Simulator sim = hovering(w, kChairView);
  int chairs = 0, couches = 0;
  for (int i = 0; i < 4000; ++i)
    for (const auto& d : sim.detect()) {
      chairs += d.class_name == "chair";
      couches += d.class_name == "couch";
      if (d.class_name == "couch") CHECK(d.class_id == 57);
    }
  CHECK(couches / double(chairs + couches) == Approx(0.2).margin(0.025));
}

TEST_CASE("the divider wall hides what stands behind it", "[simulator][detector]") {
  World w = default_world();
  const auto vase = std::find_if(w.objects.begin(), w.objects.end(), [](auto& o) { return o.id == "vase-s"; });
  REQUIRE(vase != w.objects.end());
  const Pose west_of_wall{2.5, 2.0, 1.5, 0.0};
  CHECK(hovering(w, west_of_wall).view_of(*vase).visible_fraction == 0.0);
  // A box at x = 6, y 3.5..4.5 seen from (2.5, 4.5): the sight lines to its y = 3.5 points cross
  // x = 5 at y = 3.79 (behind the wall, which ends at y = 4), the others at 4.14 and 4.5.
  World peek = w;
  peek.objects = {make_object("b", "tv", {6.0, 4.0, 0.0}, {0.3, 1.0, 0.5})};
  CHECK(hovering(peek, {2.5, 4.5, 1.5, 0.0}).view_of(peek.objects[0]).visible_fraction == Approx(2.0 / 3));
  w.walls.clear();
  CHECK(hovering(w, west_of_wall).view_of(*vase).visible_fraction == 1.0);
}

TEST_CASE("a candidate needs min_visible_fraction of its grid and min_box_px each way", "[simulator][detector]") {
  // The half-hidden box of the wall test: 2/3 of its grid points are visible.
  World w = exact_world({make_object("b", "tv", {6.0, 4.0, 0.0}, {0.3, 1.0, 0.5})}, -8);
  w.walls = default_world().walls;
  const Pose at{2.5, 4.5, 1.5, 0.0};
  w.detector.min_visible_fraction = 0.6;
  CHECK(hovering(w, at).detect().size() == 1);
  w.detector.min_visible_fraction = 0.7;
  CHECK(hovering(w, at).detect().empty());

  // A 0.2 m cube 8 m away spans about f * 0.2 / 7.9 = 12.9 px: below 14 px, above 12.
  World far = exact_world({make_object("c", "tv", {8.0, 0.0, 0.9}, {0.2, 0.2, 0.2})}, 0);
  const Pose level{0, 0, 1, 0};
  const Box box = hovering(far, level).view_of(far.objects[0]).box;
  CHECK(box.width() == Approx(428 / std::tan(deg_to_rad(40)) * 0.2 / 7.9).epsilon(1e-4));
  far.detector.min_box_px = 14;
  CHECK(hovering(far, level).detect().empty());
  far.detector.min_box_px = 12;
  CHECK(hovering(far, level).detect().size() == 1);
}

TEST_CASE("an object projects where the pinhole maths puts it", "[simulator][detector]") {
  // Box x 3.9..4.1, y -0.5..0.5, z 0.5..1.5, seen level from (0, 0, 1): f = 428 / tan 40 deg,
  // nearest face at 3.9 m, so every edge sits f * 0.5 / 3.9 = 65.39 px from the image centre.
  const double f = 428 / std::tan(deg_to_rad(40)), e = f * 0.5 / 3.9;
  const Box expected{float(428 - e), float(240 - e), float(428 + e), float(240 + e)};
  SECTION("facing east") {
    Simulator sim = hovering(exact_world({make_object("b", "tv", {4, 0, 0.5}, {0.2, 1.0, 1.0})}, 0), {0, 0, 1, 0});
    const auto d = sim.detect();
    REQUIRE(d.size() == 1);
    CHECK(d[0].class_name == "tv");
    CHECK(d[0].box.x1 == Approx(expected.x1).margin(0.01));
    CHECK(d[0].box.y1 == Approx(expected.y1).margin(0.01));
    CHECK(d[0].box.x2 == Approx(expected.x2).margin(0.01));
    CHECK(d[0].box.y2 == Approx(expected.y2).margin(0.01));
  }
  SECTION("facing north, object turned with it") {
    Simulator sim =
        hovering(exact_world({make_object("b", "tv", {4, 0, 0.5}, {0.2, 1.0, 1.0}, 90)}, 0), {4, -4, 1, kPi / 2});
    const auto d = sim.detect();
    REQUIRE(d.size() == 1);
    CHECK(d[0].box.x1 == Approx(expected.x1).margin(0.01));
    CHECK(d[0].box.y2 == Approx(expected.y2).margin(0.01));
  }
  SECTION("an object to the left appears left of the centre") {
    Simulator sim = hovering(exact_world({make_object("b", "tv", {4, 1, 0.5}, {0.2, 0.2, 1.0})}, 0), {0, 0, 1, 0});
    CHECK(sim.view_of(sim.world().objects[0]).box.center_x() < 428);
  }
  SECTION("a camera pitched down 10 degrees sees a point at eye level f tan 10 deg above the centre") {
    Simulator sim =
        hovering(exact_world({make_object("b", "tv", {4, 0, 0.99}, {0.02, 0.02, 0.02})}, -10), {0, 0, 1, 0});
    const Box b = sim.view_of(sim.world().objects[0]).box;
    CHECK(b.center_x() == Approx(428).margin(0.5));
    CHECK(b.center_y() == Approx(240 - f * std::tan(deg_to_rad(10))).margin(0.5));
  }
}

TEST_CASE("flying into the divider is a collision with it", "[simulator][dynamics]") {
  Simulator sim = hovering(default_world(), {4.0, 2.0, 1.5, 0.0});
  for (int i = 0; i < 100 && !sim.failure(); ++i) sim.step({0.5, 0, 0, 0}, 0.1);
  REQUIRE(sim.failure());
  CHECK(*sim.failure() == "collision with wall divider");
  CHECK(sim.pose().x == Approx(5.0 - 0.25).margin(0.03));
  CHECK(sim.flying_state() == FlyingState::emergency);
}

TEST_CASE("flying over the divider's top is no collision", "[simulator][dynamics]") {
  World w = default_world();
  w.vehicle.drift_sigma_mps = 0;
  Simulator sim = hovering(w, {4.0, 2.0, 2.7, 0.0});
  for (int i = 0; i < 40; ++i) sim.step({0.5, 0, 0, 0}, 0.1);
  CHECK_FALSE(sim.failure());
  CHECK(sim.pose().x > 5.5);
}

TEST_CASE("leaving the arena, the ceiling and objects end the trial", "[simulator][dynamics]") {
  SECTION("west edge") {
    Simulator sim = hovering(default_world(), {1.0, 2.7, 1.5, kPi});
    for (int i = 0; i < 100 && !sim.failure(); ++i) sim.step({0.5, 0, 0, 0}, 0.1);
    REQUIRE(sim.failure());
    CHECK(*sim.failure() == "left the arena");
    CHECK(sim.pose().x == Approx(0).margin(0.06));
  }
  SECTION("ceiling") {
    Simulator sim = hovering(default_world(), {1.0, 3.0, 1.5, 0});
    for (int i = 0; i < 100 && !sim.failure(); ++i) sim.step({0, 0, 0.5, 0}, 0.1);
    REQUIRE(sim.failure());
    CHECK(*sim.failure() == "hit the ceiling");
  }
  SECTION("a chair, flying low") {
    Simulator sim = hovering(default_world(), {3.6, 4.0, 0.5, kPi / 2});
    for (int i = 0; i < 100 && !sim.failure(); ++i) sim.step({0.3, 0, 0, 0}, 0.1);
    REQUIRE(sim.failure());
    CHECK(*sim.failure() == "collision with chair chair-n");
    CHECK(sim.pose().y == Approx(5.3 - 0.25 - 0.25).margin(0.03));
  }
}

TEST_CASE("the reported speed is the true one scaled by a per-flight error of about 5 %", "[simulator][telemetry]") {
  World w = default_world();
  w.vehicle.drift_sigma_mps = 0;
  std::vector<double> scales;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    Simulator sim = hovering(w, {2.0, 3.0, 1.5, 0.3}, seed);
    sim.step({1.0, 0.2, 0, 0}, 2.0);
    const Point2 v = true_velocity(sim, {1.0, 0.2, 0, 0});
    const Telemetry t = sim.telemetry();
    const double scale = t.speed_x_mps / v.x;
    CHECK(t.speed_y_mps / v.y == Approx(scale).epsilon(1e-3));  // one factor, the direction kept
    scales.push_back(scale);
  }
  const double m = mean(scales);
  double var = 0;
  for (double s : scales) var += (s - m) * (s - m);
  CHECK(m == Approx(1.0).margin(0.01));                                       // 3 standard errors of 0.05 / 20
  CHECK(std::sqrt(var / (scales.size() - 1)) == Approx(0.05).margin(0.008));  // ~4.5 standard errors
}

TEST_CASE("velocity follows a command with a first-order lag of response_time_s", "[simulator][dynamics]") {
  World w = default_world();
  w.vehicle.drift_sigma_mps = 0;
  Simulator sim = hovering(w, {2.0, 3.0, 1.5, 0.0});
  sim.step({1.0, 0, 0, 0}, w.vehicle.response_time_s);
  CHECK(true_velocity(sim, {1.0, 0, 0, 0}).x == Approx(1.0 * (1 - std::exp(-1.0))).margin(0.005));
  CHECK(sim.flying_state() == FlyingState::flying);

  Simulator left = hovering(w, {2.0, 3.0, 1.5, 0.0});
  left.step({0, 0.5, 0, 0}, 5 * w.vehicle.response_time_s);
  CHECK(true_velocity(left, {0, 0.5, 0, 0}).y == Approx(0.5).margin(0.01));  // lateral is left-positive

  Simulator turn = hovering(w, {2.0, 3.0, 1.5, 0.0});
  turn.step({0, 0, 0, 0.5}, 2.0);  // 50 deg/s once settled, minus the lag's 0.25 s
  CHECK(turn.pose().yaw == Approx(deg_to_rad((2.0 - 0.25) * 50)).margin(0.01));
}

TEST_CASE("takeoff climbs to 1 m through takingoff, land returns to the floor", "[simulator][dynamics]") {
  Simulator sim(default_world(), 1);
  CHECK(sim.flying_state() == FlyingState::landed);
  sim.step({1, 0, 0, 0}, 1.0);
  CHECK(sim.pose().z == 0);  // commands do nothing on the ground
  sim.takeoff();
  sim.step({}, 1.0);
  CHECK(sim.flying_state() == FlyingState::takingoff);
  CHECK(sim.pose().z == Approx(0.5));
  sim.step({}, 1.1);
  CHECK(sim.flying_state() == FlyingState::hovering);
  CHECK(sim.pose().z == Approx(1.0));
  sim.land();
  sim.step({}, 2.5);
  CHECK(sim.flying_state() == FlyingState::landed);
  CHECK(sim.pose().z == 0);
  CHECK(sim.time_s() == Approx(5.6));
}

TEST_CASE("emergency cuts the motors at once", "[simulator][dynamics]") {
  Simulator sim = hovering(default_world(), {2.0, 3.0, 1.5, 0.0});
  sim.emergency();
  CHECK(sim.flying_state() == FlyingState::emergency);
  CHECK(sim.pose().z == 0);
  CHECK(sim.telemetry().speed_x_mps == 0);
}

TEST_CASE("a frame carries time, detections, telemetry, ground truth and optionally the picture", "[simulator]") {
  Simulator sim = hovering(chair_world(), kChairView);
  sim.step({}, 0.5);
  const Frame f = sim.frame();
  CHECK(f.timestamp_s == Approx(0.5));
  CHECK(f.detections.has_value());
  CHECK(f.image.empty());
  REQUIRE(f.T_world_body);
  CHECK(f.T_world_body->x == Approx(2.0).margin(0.05));
  const Frame g = sim.frame(true);
  CHECK(g.image.cols == 856);
  CHECK(g.image.rows == 480);
}

TEST_CASE("the rendered view shows the objects over a floor", "[simulator][render]") {
  World w = default_world();
  const Pose at{2.5, 3.0, 1.5, kPi / 2};  // facing north, the desk straight ahead
  const cv::Mat with_desk = hovering(w, at).render();
  REQUIRE(with_desk.type() == CV_8UC3);
  cv::Scalar m, sd;
  cv::meanStdDev(with_desk, m, sd);
  CHECK(sd[0] + sd[1] + sd[2] > 30);  // not blank

  const auto desk = std::find_if(w.objects.begin(), w.objects.end(), [](auto& o) { return o.id == "desk-n"; });
  const Box box = hovering(w, at).view_of(*desk).box;
  REQUIRE(box.width() > 20);
  w.objects.erase(desk);
  const cv::Mat without_desk = hovering(w, at).render();
  const cv::Rect inner(int(box.x1 + 0.3f * box.width()), int(box.y1 + 0.3f * box.height()), int(0.4f * box.width()),
                       int(0.4f * box.height()));
  cv::Mat diff;
  cv::absdiff(with_desk(inner), without_desk(inner), diff);
  const cv::Scalar d = cv::mean(diff);
  CHECK(d[0] + d[1] + d[2] > 30);
  CHECK(cv::norm(with_desk(cv::Rect(0, 470, 20, 10)), without_desk(cv::Rect(0, 470, 20, 10))) == 0);
}
