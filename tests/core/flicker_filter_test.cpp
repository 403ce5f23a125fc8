#include <catch2/catch.hpp>

#include "semvtr/core/flicker_filter.hpp"

using namespace semvtr;

namespace {

Detection chair(float x, float confidence = 0.9f) { return {56, "chair", {x, 200, x + 80, 320}, confidence}; }
Scene scene(std::vector<Detection> objects) { return Scene{std::move(objects)}; }

}  // namespace

TEST_CASE("flicker: an object missed in one frame stays, at the box it was last seen with", "[flicker]") {
  FlickerFilter f;                                       // 2 of the last 4 frames
  CHECK(f.update(scene({chair(100)})).objects.empty());  // seen once: not yet
  CHECK(f.update(scene({chair(104)})).objects.size() == 1);
  const Scene missed = f.update(scene({}));
  REQUIRE(missed.objects.size() == 1);
  CHECK(missed.objects[0].box.x1 == 104.0f);
  CHECK(f.update(scene({})).objects.size() == 1);  // seen 2 of the last 4
  CHECK(f.update(scene({})).objects.empty());      // 1 of the last 4
}

TEST_CASE("flicker: something seen in one frame only never shows", "[flicker]") {
  FlickerFilter f;
  for (int k = 0; k < 3; ++k) f.update(scene({chair(100)}));
  const Scene out = f.update(scene({chair(100), chair(600)}));  // a false positive far away
  REQUIRE(out.objects.size() == 1);
  CHECK(out.objects[0].box.x1 == 100.0f);
  CHECK(f.update(scene({chair(100)})).objects.size() == 1);
}

TEST_CASE("flicker: two objects of one class keep their own boxes", "[flicker]") {
  FlickerFilter f;
  f.update(scene({chair(100), chair(400)}));
  f.update(scene({chair(408), chair(106)}));        // order swapped, both moved a little
  const Scene out = f.update(scene({chair(412)}));  // the left one missed
  REQUIRE(out.objects.size() == 2);
  std::vector<float> x{out.objects[0].box.x1, out.objects[1].box.x1};
  std::sort(x.begin(), x.end());
  CHECK(x == std::vector<float>{106.0f, 412.0f});
}

TEST_CASE("flicker: one frame looked back over passes the scene through", "[flicker]") {
  FlickerConfig c;
  c.frames = 1;
  FlickerFilter f(c);
  CHECK(f.update(scene({chair(100), chair(600)})).objects.size() == 2);
  CHECK(f.update(scene({})).objects.empty());
}
