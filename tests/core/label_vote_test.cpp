#include <catch2/catch.hpp>

#include "semvtr/core/label_vote.hpp"

using namespace semvtr;

namespace {

Detection named(int id, const char* name, float x, float confidence = 0.5f) {
  return {id, name, {x, 200, x + 100, 280}, confidence};
}
Detection kite(float x, float confidence = 0.5f) { return named(38, "kite", x, confidence); }
Detection surfboard(float x, float confidence = 0.5f) { return named(41, "surfboard", x, confidence); }
Detection vase(float x, float confidence = 0.5f) { return named(85, "vase", x, confidence); }
Scene scene(std::vector<Detection> objects) { return Scene{std::move(objects)}; }

LabelVoteConfig over(int frames) {
  LabelVoteConfig c;
  c.frames = frames;
  return c;
}

}  // namespace

TEST_CASE("labels: with frames 0 every name passes as the detector gave it", "[labels]") {
  LabelVote v(over(0));
  v.update(scene({kite(100)}));
  CHECK(v.update(scene({surfboard(100)})) == scene({surfboard(100)}));
}

TEST_CASE("labels: a name flipped for a frame is reported under the object's lasting name", "[labels]") {
  LabelVote v(over(4));
  for (int k = 0; k < 4; ++k) v.update(scene({kite(100 + 5 * k)}));
  const Scene out = v.update(scene({surfboard(120, 0.6f)}));
  REQUIRE(out.objects.size() == 1);
  CHECK(out.objects[0].class_name == "kite");
  CHECK(out.objects[0].class_id == 38);
  CHECK(out.objects[0].box.x1 == 120.0f);  // the box and confidence as seen
  CHECK(out.objects[0].confidence == 0.6f);
}

TEST_CASE("labels: a name given for long enough takes over as the old votes decay", "[labels]") {
  // 4 kites of 0.5 decaying by 2^(-1/4) per sighting weigh 1.571; after k surfboards the kite
  // weighs 1.571 * 0.841^k and the surfboard 0.5 * (1 + ... + 0.841^(k-1)): 1.321 / 0.5,
  // 1.111 / 0.920, 0.934 / 1.274.
  LabelVote v(over(4));
  for (int k = 0; k < 4; ++k) v.update(scene({kite(100)}));
  CHECK(v.update(scene({surfboard(100)})).objects[0].class_name == "kite");
  CHECK(v.update(scene({surfboard(100)})).objects[0].class_name == "kite");
  CHECK(v.update(scene({surfboard(100)})).objects[0].class_name == "surfboard");
}

TEST_CASE("labels: two objects side by side keep their own names when both flip", "[labels]") {
  LabelVote v(over(4));
  for (int k = 0; k < 3; ++k) v.update(scene({kite(100), vase(400)}));
  const Scene out = v.update(scene({vase(100), kite(400)}));
  REQUIRE(out.objects.size() == 2);
  CHECK(out.objects[0].class_name == "kite");
  CHECK(out.objects[1].class_name == "vase");
}

TEST_CASE("labels: an object unseen for longer than max_missed frames starts afresh", "[labels]") {
  LabelVoteConfig c = over(4);
  c.max_missed = 2;
  LabelVote v(c);
  for (int k = 0; k < 4; ++k) v.update(scene({kite(100)}));
  for (int k = 0; k < 3; ++k) v.update(scene({}));
  CHECK(v.update(scene({surfboard(100)})).objects[0].class_name == "surfboard");
}

TEST_CASE("labels: an object unseen for max_missed frames keeps its name", "[labels]") {
  LabelVoteConfig c = over(4);
  c.max_missed = 2;
  LabelVote v(c);
  for (int k = 0; k < 4; ++k) v.update(scene({kite(100)}));
  for (int k = 0; k < 2; ++k) v.update(scene({}));
  CHECK(v.update(scene({surfboard(100)})).objects[0].class_name == "kite");
}

TEST_CASE("labels: a box that does not overlap the track's is another object", "[labels]") {
  LabelVote v(over(4));
  for (int k = 0; k < 4; ++k) v.update(scene({kite(100)}));
  // Grown twice about their centres, boxes 100 px wide and 400 px apart do not meet.
  CHECK(v.update(scene({surfboard(500)})).objects[0].class_name == "surfboard");
}
