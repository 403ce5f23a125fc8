// Generated worlds (world_generator.hpp): valid files, the invariants they promise, determinism.

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <set>

#include "semvtr/core/angles.hpp"
#include "semvtr/drone/world.hpp"
#include "semvtr/drone/world_generator.hpp"

using namespace semvtr;

namespace {

const std::vector<std::uint64_t> kSeeds = {1, 2, 3};

// The kind's arena sides as the issue asks for them (long side, short side; metres).
struct Sides {
  double long_min, long_max, short_min, short_max;
};

Sides expected_sides(WorldKind kind) {
  switch (kind) {
    case WorldKind::room:
      return {8, 12, 5, 8};
    case WorldKind::hall:
      return {15, 30, 10, 18};
    case WorldKind::corridor:
      return {20, 40, 2, 4};
    case WorldKind::warehouse:
      return {14, 24, 10, 21};
    case WorldKind::outdoor:
      return {30, 60, 20, 40};
    case WorldKind::loop:
      return {11, 16, 7, 10};
  }
  return {};
}

// Generated, written out and read back by the loader, as a user would get it.
World reloaded(WorldKind kind, std::uint64_t seed) {
  return parse_world(to_json(generate_world(kind, seed)), "generated");
}

// All four corners of the turned footprint inside the arena.
bool footprint_inside(const World& w, const WorldObject& o) {
  const double c = std::cos(deg_to_rad(o.yaw_deg)), s = std::sin(deg_to_rad(o.yaw_deg));
  for (double fx : {-0.5, 0.5})
    for (double fy : {-0.5, 0.5}) {
      const double x = o.position.x + c * fx * o.size.x - s * fy * o.size.y;
      const double y = o.position.y + s * fx * o.size.x + c * fy * o.size.y;
      if (x < w.arena.min.x - 1e-9 || x > w.arena.max.x + 1e-9 || y < w.arena.min.y - 1e-9 || y > w.arena.max.y + 1e-9)
        return false;
    }
  return true;
}

// The most consecutive values below `floor`.
int longest_thin_run(const std::vector<double>& counts, double floor) {
  int run = 0, longest = 0;
  for (double n : counts) longest = std::max(longest, run = n < floor ? run + 1 : 0);
  return longest;
}

}  // namespace

TEST_CASE("every kind has a name that finds it again", "[generator]") {
  REQUIRE(world_kinds().size() == 6);
  for (const auto& k : world_kinds()) CHECK(world_kind_named(k.name) == k.kind);
  CHECK_FALSE(world_kind_named("castle"));
}

TEST_CASE("generated worlds load through parse_world and keep their invariants", "[generator]") {
  for (const auto& k : world_kinds())
    for (auto seed : kSeeds) {
      INFO(k.name << " seed " << seed);
      const World w = reloaded(k.kind, seed);
      CHECK(w.name == std::string(k.name) + "-" + std::to_string(seed));
      const Sides s = expected_sides(k.kind);
      const double dx = w.arena.max.x - w.arena.min.x, dy = w.arena.max.y - w.arena.min.y;
      CHECK(std::max(dx, dy) >= s.long_min);
      CHECK(std::max(dx, dy) <= s.long_max);
      CHECK(std::min(dx, dy) >= s.short_min);
      CHECK(std::min(dx, dy) <= s.short_max);
      for (const auto& o : w.objects) CHECK(footprint_inside(w, o));
      // Clear of walls, objects and the arena's edge by the vehicle radius and the 0.3 m margin.
      CHECK(path_clearance_m(w) >= w.vehicle.radius_m + 0.3 - 1e-9);
      CHECK(start_disc_inside_arena(w));
      CHECK(w.repeat.start_radius_m >= 0.3);
      CHECK(start_disc_clear_fraction(w) >= 0.75);
      // At most 2 checks 0.25 m apart in a row expect fewer than 2 detections (0.5 m).
      CHECK(longest_thin_run(expected_objects_along_path(w, 0.25), 2.0) <= 2);
    }
}

TEST_CASE("indoor worlds succeed within 0.5 m, outdoor ones within 0.8-1 m and fly 2.5-3.5 m high", "[generator]") {
  for (const auto& k : world_kinds()) {
    INFO(k.name);
    const World w = generate_world(k.kind, 7);
    if (k.outdoor) {
      CHECK(w.repeat.success_radius_m >= 0.8);
      CHECK(w.repeat.success_radius_m <= 1.0);
      for (double z : w.repeat.altitudes_m) CHECK((z >= 2.5 && z <= 3.5));
    } else {
      CHECK(w.repeat.success_radius_m == 0.5);
      CHECK(w.teach.altitude_m <= 1.7);
    }
  }
}

TEST_CASE("a corridor's sides repeat the same few classes", "[generator]") {
  const World w = generate_world(WorldKind::corridor, 4);
  std::set<std::string> classes;
  for (const auto& o : w.objects) classes.insert(o.class_name);
  CHECK(w.objects.size() >= 10);
  CHECK(classes.size() <= 5);  // two or three in the pattern, a few more to mend or at the end
}

TEST_CASE("a loop's route passes its end's place on the first lap too", "[generator]") {
  const World w = generate_world(WorldKind::loop, 5);
  const Point2 end = w.teach.path.back();
  const auto& p = w.teach.path;
  // The second waypoint is the corner the route passes again just before the end.
  CHECK(p.size() == 7);
  CHECK(p[1] == p[5]);
  CHECK(std::hypot(end.x - p[1].x, end.y - p[1].y) < std::hypot(p[2].x - p[1].x, p[2].y - p[1].y));
}

TEST_CASE("the same kind and seed give the same world, another seed another", "[generator]") {
  for (const auto& k : world_kinds()) {
    INFO(k.name);
    const auto a = to_json(generate_world(k.kind, 11)).dump();
    CHECK(a == to_json(generate_world(k.kind, 11)).dump());
    CHECK(a != to_json(generate_world(k.kind, 12)).dump());
  }
}

TEST_CASE("to_json writes a world parse_world reads back equal", "[generator][world]") {
  const World w = generate_world(WorldKind::room, 3);
  const World back = parse_world(to_json(w), "again");
  CHECK(to_json(back) == to_json(w));
  CHECK(back.objects.size() == w.objects.size());
  CHECK(back.objects.front().class_id == w.objects.front().class_id);
}
