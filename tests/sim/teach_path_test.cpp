#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>

#include "semvtr/drone/repeat_start.hpp"
#include "semvtr/drone/simulator.hpp"
#include "semvtr/drone/teach_path.hpp"

using namespace semvtr;

namespace {
constexpr double kPi = std::numbers::pi;
const std::string kWorlds = std::string(SEMVTR_SHARED_DIR) + "/worlds";
}  // namespace

TEST_CASE("the rounded teach path is as long as its lines and arcs", "[teach]") {
  // sfu-arena: 4 + 5 + 2.4 m of segments, two right-angle corners of radius 0.4 m, each taking
  // 0.4 m from both adjacent segments and adding a quarter circle.
  const TeachPath path(default_world().teach);
  CHECK(path.length_m() == Approx(11.4 - 2 * 2 * 0.4 + 2 * 0.4 * kPi / 2).epsilon(1e-12));

  // A 60 degree corner: the arc takes r tan 30 deg from each side and adds r * pi / 3.
  TeachSpec t;
  t.path = {{0, 0}, {2, 0}, {2 + 2 * std::cos(kPi / 3), 2 * std::sin(kPi / 3)}};
  t.corner_radius_m = 0.5;
  const double r = 0.5;
  CHECK(TeachPath(t).length_m() == Approx(4 - 2 * r * std::tan(kPi / 6) + r * kPi / 3).epsilon(1e-12));
}

TEST_CASE("poses along the path sit on its lines and arcs, facing along it", "[teach]") {
  const TeachPath path(default_world().teach);
  const Pose start = path.pose_at(0);
  CHECK(start.x == Approx(2.5));
  CHECK(start.y == Approx(0.8));
  CHECK(start.z == Approx(1.5));
  CHECK(start.yaw == Approx(kPi / 2));
  // Middle of the first corner (north turning east): centre (2.9, 4.4), radius 0.4.
  const Pose mid = path.pose_at(3.6 + 0.4 * kPi / 4);
  CHECK(mid.x == Approx(2.9 - 0.4 * std::cos(kPi / 4)));
  CHECK(mid.y == Approx(4.4 + 0.4 * std::sin(kPi / 4)));
  CHECK(mid.yaw == Approx(kPi / 4));
  CHECK(path.curvature_at(3.7) == Approx(-1 / 0.4));
  const Pose end = path.pose_at(path.length_m() + 5);
  CHECK(end.x == Approx(7.5));
  CHECK(end.y == Approx(2.4));
  CHECK(end.yaw == Approx(-kPi / 2));
  const auto samples = path.sample(0.1);
  CHECK(samples.size() == static_cast<std::size_t>(std::ceil(path.length_m() / 0.1)) + 1);
}

TEST_CASE("a point projects onto the path with its signed lateral offset", "[teach]") {
  const TeachPath path(default_world().teach);
  const auto p = path.project({2.3, 2.0}, 0, path.length_m());  // 0.2 m west of the first leg
  CHECK(p.s == Approx(1.2));
  CHECK(p.lateral_m == Approx(0.2));                            // heading north, west is left
  const auto q = path.project({2.9, 4.4}, 0, path.length_m());  // the first corner's centre
  CHECK(q.lateral_m == Approx(-0.4));
}

TEST_CASE("the teach autopilot flies the rounded path within 5 cm", "[teach]") {
  for (const char* name : {"sfu-arena.json", "office-loop.json"}) {
    INFO(name);
    const World world = load_world(kWorlds + "/" + name);
    TeachAutopilot pilot(world);
    Simulator sim(world, 7);
    sim.reset(pilot.start_pose(), FlyingState::hovering);
    const double dt = 1.0 / world.camera.fps;
    double worst = 0;
    double t = 0;
    while (!pilot.finished() && t < 2 * pilot.duration_s()) {
      sim.step(pilot.command(sim.pose()), dt);
      t += dt;
      const auto p =
          pilot.path().project({sim.pose().x, sim.pose().y}, pilot.progress_m() - 0.5, pilot.progress_m() + 0.5);
      worst = std::max(worst, std::abs(p.lateral_m));
      REQUIRE_FALSE(sim.failure());
    }
    CHECK(pilot.finished());
    CHECK(worst < 0.05);
    CHECK(t == Approx(pilot.duration_s()).epsilon(0.1));
    const Pose end = pilot.path().pose_at(pilot.path().length_m());
    CHECK(std::hypot(sim.pose().x - end.x, sim.pose().y - end.y) < 0.05);
    CHECK(sim.pose().z == Approx(world.teach.altitude_m).margin(0.05));
  }
}

TEST_CASE("repeat starts lie in the start disc, clear of obstacles, at a listed altitude", "[repeat]") {
  const World world = default_world();
  std::mt19937_64 rng(3);
  const Point2 first = world.teach.path[0];
  double sum_yaw = 0, far = 0;
  int high = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const Pose p = sample_repeat_start(world, rng);
    const double d = std::hypot(p.x - first.x, p.y - first.y);
    CHECK(d <= world.repeat.start_radius_m);
    far = std::max(far, d);
    CHECK(clear_of_obstacles(world, {p.x, p.y}));
    CHECK((p.z == 1.5 || p.z == 2.1));
    high += p.z == 2.1;
    CHECK(p.yaw >= -kPi);
    CHECK(p.yaw < kPi);
    sum_yaw += p.yaw;
  }
  CHECK(far > 4.0);
  CHECK(high / double(n) == Approx(0.5).margin(0.05));
  CHECK(sum_yaw / n == Approx(0).margin(0.15));

  // The vehicle fits: hovering there for a moment is no collision.
  std::mt19937_64 rng2(5);
  for (int i = 0; i < 50; ++i) {
    Simulator sim(world, 1);
    sim.reset(sample_repeat_start(world, rng2), FlyingState::hovering);
    sim.step({}, 0.05);
    CHECK_FALSE(sim.failure());
  }
}

TEST_CASE("without random_heading a repeat start faces along the first segment", "[repeat]") {
  World world = default_world();
  world.repeat.random_heading = false;
  std::mt19937_64 rng(1);
  CHECK(sample_repeat_start(world, rng).yaw == Approx(kPi / 2));
  world.repeat.start_radius_m = 0;
  world.objects[0].position = {world.teach.path[0].x, world.teach.path[0].y, 0};  // block the start
  CHECK_THROWS_AS(sample_repeat_start(world, rng), std::runtime_error);
}

TEST_CASE("clear_of_obstacles refuses walls, objects and the arena edge", "[repeat]") {
  const World world = default_world();
  CHECK(clear_of_obstacles(world, {2.5, 0.8}));
  CHECK_FALSE(clear_of_obstacles(world, {5.1, 2.0}));  // the divider
  CHECK_FALSE(clear_of_obstacles(world, {0.6, 2.0}));  // plant-w's footprint edge is at 0.6
  CHECK_FALSE(clear_of_obstacles(world, {0.1, 1.0}));  // the arena edge
}

TEST_CASE("repeat starts are reachable: never inside a walled-in block", "[repeat]") {
  const World world = load_world(std::string(SEMVTR_SHARED_DIR) + "/worlds/office-loop.json");
  std::mt19937_64 rng(9);
  int inside = 0;
  for (int i = 0; i < 500; ++i) {
    const Pose p = sample_repeat_start(world, rng);
    inside += p.x > 3.0 && p.x < 9.0 && p.y > 2.5 && p.y < 5.5;  // the central block's walls
  }
  CHECK(inside == 0);
}
