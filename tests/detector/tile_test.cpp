// The far-field tile: where it lies in the frame, and which of its detections join the frame's.

#include <catch2/catch.hpp>

#include "detail/tile.hpp"

using namespace semvtr;
using detail::PixelRect;

namespace {

Detection det(int class_id, Box box, float confidence) {
  return {class_id, "c" + std::to_string(class_id), box, confidence};
}

}  // namespace

TEST_CASE("the tile is centred on the frame's middle column at the asked height") {
  CHECK(detail::tile_rect(856, 480, 300, 0.5f) == PixelRect{278, 90, 300, 300});
  CHECK(detail::tile_rect(856, 480, 300, 0.6f) == PixelRect{278, 138, 300, 300});
}

TEST_CASE("a tile that would leave the frame is moved inside it and no larger than it") {
  CHECK(detail::tile_rect(856, 480, 300, 0.0f) == PixelRect{278, 0, 300, 300});
  CHECK(detail::tile_rect(856, 480, 300, 1.0f) == PixelRect{278, 180, 300, 300});
  CHECK(detail::tile_rect(856, 480, 1000, 0.5f) == PixelRect{188, 0, 480, 480});
}

TEST_CASE("a detection in the tile moves into frame pixels and joins the frame's") {
  const PixelRect r{278, 90, 300, 300};
  const auto merged =
      detail::merge_tile({det(1, {0, 0, 50, 50}, 0.9f)}, {det(2, {100, 120, 140, 150}, 0.6f)}, r, 856, 480, 0.5f, 10);
  REQUIRE(merged.size() == 2);
  CHECK(merged[1].box == Box{378, 210, 418, 240});
  CHECK(merged[1].class_id == 2);
}

TEST_CASE("a tile detection cut by a tile edge inside the frame is left out") {
  const PixelRect r{278, 90, 300, 300};
  const auto left = det(2, {1, 100, 40, 150}, 0.8f);       // at the tile's left edge
  const auto bottom = det(2, {100, 250, 140, 299}, 0.8f);  // at its bottom edge
  CHECK(detail::merge_tile({}, {left, bottom}, r, 856, 480, 0.5f, 10).empty());
}

TEST_CASE("a tile edge on the frame's border does not cut") {
  const PixelRect r{278, 0, 300, 300};  // its top is the frame's
  const auto merged = detail::merge_tile({}, {det(2, {100, 0, 140, 30}, 0.8f)}, r, 856, 480, 0.5f, 10);
  REQUIRE(merged.size() == 1);
  CHECK(merged[0].box == Box{378, 0, 418, 30});
}

TEST_CASE("what the whole frame found already is not added again") {
  const PixelRect r{278, 90, 300, 300};
  const auto whole = det(3, {400, 200, 480, 280}, 0.5f);
  const auto same = det(3, {124, 112, 200, 188}, 0.9f);  // IoU 0.9 with it in frame pixels
  const auto part = det(3, {130, 120, 160, 150}, 0.9f);  // inside it
  const auto merged = detail::merge_tile({whole}, {same, part}, r, 856, 480, 0.5f, 10);
  REQUIRE(merged.size() == 1);
  CHECK(merged[0] == whole);
}

TEST_CASE("another label the tile gives an object the whole frame saw is left out") {
  const PixelRect r{278, 90, 300, 300};
  const auto whole = det(3, {400, 200, 480, 280}, 0.5f);
  const auto flipped = det(4, {124, 112, 200, 188}, 0.9f);  // IoU 0.9, another class
  const auto part = det(4, {130, 120, 160, 150}, 0.9f);     // inside it, another class: kept
  const auto merged = detail::merge_tile({whole}, {flipped, part}, r, 856, 480, 0.5f, 10);
  REQUIRE(merged.size() == 2);
  CHECK(merged[0].box == Box{408, 210, 438, 240});
  CHECK(merged[1] == whole);
}

TEST_CASE("the merged detections are strongest first and at most max_keep") {
  const PixelRect r{278, 90, 300, 300};
  const auto merged = detail::merge_tile({det(1, {0, 0, 10, 10}, 0.5f), det(1, {20, 0, 30, 10}, 0.4f)},
                                         {det(2, {100, 100, 120, 120}, 0.45f)}, r, 856, 480, 0.5f, 2);
  REQUIRE(merged.size() == 2);
  CHECK(merged[0].confidence == 0.5f);
  CHECK(merged[1].confidence == 0.45f);
}

TEST_CASE("tiles in a row overlap by half a tile about the frame's middle") {
  CHECK(detail::tile_row(856, 480, 300, 1, 0.5f) == std::vector<PixelRect>{{278, 90, 300, 300}});
  CHECK(detail::tile_row(856, 480, 300, 2, 0.5f) == std::vector<PixelRect>{{203, 90, 300, 300}, {353, 90, 300, 300}});
  CHECK(detail::tile_row(856, 480, 300, 3, 0.5f) ==
        std::vector<PixelRect>{{128, 90, 300, 300}, {278, 90, 300, 300}, {428, 90, 300, 300}});
}

TEST_CASE("a row wider than the frame stays inside it") {
  const auto row = detail::tile_row(856, 480, 400, 4, 0.5f);  // 400 + 3 x 200 = 1000 px
  REQUIRE(row.size() == 4);
  CHECK(row.front().x == 0);
  CHECK(row.back().x == 456);
}

TEST_CASE("an object found by two overlapping tiles is added once") {
  const auto row = detail::tile_row(856, 480, 300, 2, 0.5f);
  const Box in_frame{400, 200, 450, 250};  // inside both tiles
  const auto local = [&](const PixelRect& r) {
    return det(5, {in_frame.x1 - r.x, in_frame.y1 - r.y, in_frame.x2 - r.x, in_frame.y2 - r.y}, 0.7f);
  };
  auto found = detail::merge_tile({}, {local(row[0])}, row[0], 856, 480, 0.5f, 10);
  found = detail::merge_tile(std::move(found), {local(row[1])}, row[1], 856, 480, 0.5f, 10);
  REQUIRE(found.size() == 1);
  CHECK(found[0].box == in_frame);
}

TEST_CASE("of two names the tile gives one object, the stronger is kept") {
  const PixelRect r{278, 90, 300, 300};
  const auto kite = det(38, {100, 100, 160, 150}, 0.5f);
  const auto surfboard = det(41, {102, 100, 162, 150}, 0.43f);
  const auto merged = detail::merge_tile({}, {kite, surfboard}, r, 856, 480, 0.5f, 10);
  REQUIRE(merged.size() == 1);
  CHECK(merged[0].class_id == 38);
}
