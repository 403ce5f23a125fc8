// The change report scored against a simulated world's truth (app/experiment/change_truth.hpp).

#include <catch2/catch.hpp>

#include "experiment/change_truth.hpp"
#include "semvtr/drone/simulator.hpp"

using namespace semvtr;
using namespace semvtr::app;

namespace {

WorldObject thing(std::string id, double x, double yaw = 0) {
  WorldObject o;
  o.id = std::move(id);
  o.class_name = "chair";
  o.class_id = 56;
  o.position = {x, 1, 0};
  o.size = {0.5, 0.5, 1};
  o.yaw_deg = yaw;
  return o;
}

TaughtObject taught(int id, ObjectChange change, int expected = 10) {
  TaughtObject o;
  o.id = id;
  o.change = change;
  o.expected = expected;
  return o;
}

}  // namespace

TEST_CASE("true changes: an object of the teach world moved (> 1 cm or 1 degree), removed, or unchanged") {
  World teach, repeat;
  teach.objects = {thing("a", 1), thing("b", 2), thing("c", 3), thing("d", 4)};
  repeat.objects = {thing("a", 1.005), thing("b", 2.5), thing("d", 4, 10)};
  const auto t = true_changes(teach, repeat);
  CHECK(t.at("a") == TrueChange::unchanged);
  CHECK(t.at("b") == TrueChange::moved);
  CHECK(t.at("c") == TrueChange::removed);
  CHECK(t.at("d") == TrueChange::moved);
}

TEST_CASE("a taught object is the world object whose true box its keyframes' boxes overlap") {
  const World world = world_named("sfu-arena");
  Simulator sim(world, 1);
  const Pose pose{2.5, 0.8, 1.5, 1.5707963};  // the teach start, facing north
  sim.set_pose(pose);
  const WorldObject* seen = nullptr;
  Box box;
  for (const WorldObject& o : world.objects) {
    const ObjectView v = sim.view_of(o);
    if (v.visible_fraction > 0.9 && v.box.area() > 400) {
      seen = &o;
      box = v.box;
      break;
    }
  }
  REQUIRE(seen);
  Route route;
  route.camera = sim.camera();
  for (int k = 0; k < 5; ++k) {  // min_track_keyframes
    Keyframe kf;
    kf.T_world_body = pose;
    kf.scene.objects = {{seen->class_id, seen->class_name, box, 0.9f}};
    route.keyframes.push_back(kf);
  }
  CHECK(identify_objects(route, world, {}) == std::vector<std::string>{seen->id});
  // Half a box off: IoU (w/2 h) / (2 w h - w/2 h) = 1/3, above min_iou 0.3, below 0.4.
  for (Keyframe& kf : route.keyframes) {
    kf.scene.objects[0].box.x1 += box.width() / 2;
    kf.scene.objects[0].box.x2 += box.width() / 2;
  }
  CHECK(identify_objects(route, world, {}, 0.3) == std::vector<std::string>{seen->id});
  CHECK(identify_objects(route, world, {}, 0.4) == std::vector<std::string>{""});
}

TEST_CASE("the score counts each viewed world object per repeat once, by its most expected taught object") {
  // Taught objects 0, 1 are world object "moved"; 2 is "gone"; 3 is "same"; 4 is no world object.
  const std::vector<std::string> identity = {"moved", "moved", "gone", "same", ""};
  const std::map<std::string, TrueChange> truth = {
      {"moved", TrueChange::moved}, {"gone", TrueChange::removed}, {"same", TrueChange::unchanged}};
  ChangeReport r1, r2;
  r1.objects = {taught(0, ObjectChange::displaced, 20), taught(1, ObjectChange::as_taught, 5),
                taught(2, ObjectChange::missing), taught(3, ObjectChange::displaced), taught(4, ObjectChange::missing)};
  r2.objects = {taught(0, ObjectChange::as_taught), taught(1, ObjectChange::not_viewed),
                taught(2, ObjectChange::not_viewed), taught(3, ObjectChange::as_taught),
                taught(4, ObjectChange::missing)};
  r2.new_objects.resize(2);
  ChangeHistory h;
  h.objects = {{0, "chair", 0, 0, 2, 0, 1, 1, false, {}},
               {1, "chair", 0, 0, 1, 0, 0, 1, false, {}},
               {2, "chair", 0, 0, 1, 1, 0, 0, true, {}},
               {3, "chair", 0, 0, 2, 0, 1, 1, false, {}}};
  const ChangeTruthScore s = score_changes({r1, r2}, h, identity, truth);
  CHECK(s.viewed == 5);    // r1: moved, gone, same; r2: moved, same
  CHECK(s.moved.tp == 1);  // r1's "moved" displaced (object 0: 20 expected ticks beat object 1's 5)
  CHECK(s.moved.fp == 1);  // r1's "same" displaced
  CHECK(s.moved.fn == 1);  // r2's "moved" as taught
  CHECK(s.removed.tp == 1);
  CHECK(s.removed.fp == 0);
  CHECK(s.removed.fn == 0);
  CHECK(s.changed.tp == 2);
  CHECK(s.changed.fp == 1);
  CHECK(s.flagged.tp == 1);
  CHECK(s.flagged.fp == 0);
  CHECK(s.new_objects == 2);
  CHECK(s.removed.precision() == 1.0);
  CHECK(s.moved.recall() == Approx(0.5));
}
