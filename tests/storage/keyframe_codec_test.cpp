// The keyframe record codec: byte layout, size, bounded rounding, rejection of bad input.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "semvtr/storage/keyframe_codec.hpp"
#include "store_fixtures.hpp"

using namespace semvtr;
using semvtr::test::grid_keyframe;
using semvtr::test::with_coco_names;

namespace {

Keyframe decode(const std::vector<std::uint8_t>& payload) { return decode_keyframe(payload.data(), payload.size()); }

Keyframe one_object(Box box, float confidence) {
  Keyframe k;
  k.scene.objects.push_back(Detection{56, "chair", box, confidence});
  return k;
}

}  // namespace

TEST_CASE("crc32 matches the IEEE check value", "[storage][codec]") {
  const std::string check = "123456789";
  CHECK(crc32(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()) == 0xCBF43926u);
  CHECK(crc32(nullptr, 0) == 0u);
}

TEST_CASE("a keyframe is encoded little-endian in the documented layout", "[storage][codec]") {
  Keyframe k = one_object(Box{0, 0, 1, 1.5f}, 1.0f);
  k.timestamp_s = 1.0;
  // flags, f64 1.0, count 1, class 56, confidence 255, then (v + 2048) * 2 as u16.
  const std::vector<std::uint8_t> expected = {0x00, 0,    0,    0,    0,    0,    0,    0xF0, 0x3F, 0x01, 0x00,
                                              56,   0xFF, 0x00, 0x10, 0x00, 0x10, 0x02, 0x10, 0x03, 0x10};
  CHECK(encode_keyframe(k) == expected);
}

TEST_CASE("a record is its payload length, the payload's CRC32 and the payload", "[storage][codec]") {
  const Keyframe k = grid_keyframe(3, 2);
  const std::vector<std::uint8_t> payload = encode_keyframe(k);
  const std::vector<std::uint8_t> record = encode_record(k);
  REQUIRE(record.size() == kRecordHeaderSize + payload.size());
  const std::uint32_t crc = crc32(payload.data(), payload.size());
  CHECK(record[0] == payload.size());
  CHECK(record[1] == 0);
  CHECK(record[4] == (crc & 0xFF));
  CHECK(record[7] == (crc >> 24));
  CHECK(std::equal(payload.begin(), payload.end(), record.begin() + kRecordHeaderSize));
}

TEST_CASE("the file header is the magic, version 1 and a reserved word", "[storage][codec]") {
  const std::vector<std::uint8_t> expected = {'S', 'V', 'T', 'R', 'K', 'F', '0', '1', 1, 0, 0, 0, 0, 0, 0, 0};
  CHECK(keyframe_file_header() == expected);
}

TEST_CASE("a keyframe of 8 objects with a pose takes 131 bytes as a record", "[storage][codec]") {
  // 8 header + 1 flags + 8 timestamp + 32 pose + 2 count + 8 * 10 objects.
  CHECK(encode_record(grid_keyframe(1, 8, true)).size() == 131);
  CHECK(encode_record(grid_keyframe(1, 8, false)).size() == 99);
}

TEST_CASE("values on the storage grid survive a round trip exactly", "[storage][codec]") {
  const Keyframe k = grid_keyframe(5, 8);
  CHECK(decode(encode_keyframe(k)) == with_coco_names(k));
}

TEST_CASE("class names are not stored but derived from the COCO class id", "[storage][codec]") {
  const Keyframe back = decode(encode_keyframe(one_object(Box{1, 2, 3, 4}, 0.5f)));
  REQUIRE(back.scene.objects.size() == 1);
  CHECK(back.scene.objects[0].class_name == "chair");
  Keyframe renamed = one_object(Box{1, 2, 3, 4}, 0.5f);
  renamed.scene.objects[0].class_name = "my chair";
  CHECK(decode(encode_keyframe(renamed)).scene.objects[0].class_name == "chair");
}

TEST_CASE("decoded boxes are within 0.25 px and confidences within 0.5/255", "[storage][codec]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> px(-100.0f, 4000.0f);
  std::uniform_real_distribution<float> conf(0.0f, 1.0f);
  Keyframe k;
  for (int i = 0; i < 2000; ++i)
    k.scene.objects.push_back(Detection{i % 80, "", Box{px(rng), px(rng), px(rng), px(rng)}, conf(rng)});
  const Keyframe back = decode(encode_keyframe(k));
  REQUIRE(back.scene.objects.size() == k.scene.objects.size());
  float worst_px = 0, worst_conf = 0;
  for (std::size_t i = 0; i < k.scene.objects.size(); ++i) {
    const Box& a = k.scene.objects[i].box;
    const Box& b = back.scene.objects[i].box;
    worst_px = std::max(
        {worst_px, std::abs(a.x1 - b.x1), std::abs(a.y1 - b.y1), std::abs(a.x2 - b.x2), std::abs(a.y2 - b.y2)});
    worst_conf = std::max(worst_conf, std::abs(k.scene.objects[i].confidence - back.scene.objects[i].confidence));
  }
  CHECK(worst_px <= 0.25f + 1e-3f);
  CHECK(worst_conf <= 0.5f / 255.0f + 1e-6f);
}

TEST_CASE("timestamp and pose survive a round trip exactly", "[storage][codec]") {
  Keyframe k;
  k.timestamp_s = 12.345678901234;
  k.T_world_body = Pose{1.0 / 3.0, -2e-9, 1e6, -3.14159};
  const Keyframe back = decode(encode_keyframe(k));
  CHECK(back.timestamp_s == k.timestamp_s);
  REQUIRE(back.T_world_body.has_value());
  CHECK(*back.T_world_body == *k.T_world_body);
  k.T_world_body.reset();
  CHECK_FALSE(decode(encode_keyframe(k)).T_world_body.has_value());
}

TEST_CASE("the vehicle's heading and altitude survive a round trip with or without a pose", "[storage][codec]") {
  Keyframe k = grid_keyframe(1, 8, true);
  k.heading_rad = -2.718281828;
  CHECK(encode_record(k).size() == 139);  // 131 + 8
  k.altitude_m = 1.5;
  CHECK(encode_record(k).size() == 147);  // + 8: still under the paper's 160 bytes
  CHECK(decode(encode_keyframe(k)).heading_rad == k.heading_rad);
  CHECK(decode(encode_keyframe(k)).altitude_m == k.altitude_m);
  k.altitude_m.reset();
  CHECK_FALSE(decode(encode_keyframe(k)).altitude_m.has_value());
  k.T_world_body.reset();
  const Keyframe back = decode(encode_keyframe(k));
  CHECK_FALSE(back.T_world_body.has_value());
  CHECK(back.heading_rad == k.heading_rad);
  k.heading_rad = std::nan("");
  CHECK_THROWS_WITH(encode_keyframe(k), Catch::Contains("heading"));
}

TEST_CASE("the vehicle's odometer reading survives a round trip in 8 more bytes", "[storage][codec]") {
  Keyframe k = grid_keyframe(1, 8, true);
  k.heading_rad = 0.5;
  k.altitude_m = 1.5;
  k.odometer_m = 12.375;
  CHECK(encode_record(k).size() == 155);  // 147 + 8: still under the paper's 160 bytes
  const Keyframe back = decode(encode_keyframe(k));
  CHECK(back.odometer_m == k.odometer_m);
  CHECK(back.heading_rad == k.heading_rad);
  CHECK(back.altitude_m == k.altitude_m);
  k.odometer_m.reset();
  CHECK_FALSE(decode(encode_keyframe(k)).odometer_m.has_value());
  k.odometer_m = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(encode_keyframe(k), Catch::Contains("odometer"));
}

TEST_CASE("box coordinates outside the storable range are clamped to it", "[storage][codec]") {
  const Keyframe back = decode(encode_keyframe(one_object(Box{-5000, -10.25f, 1e9f, 640}, 2.0f)));
  const Detection& d = back.scene.objects.at(0);
  CHECK(d.box.x1 == kBoxMinPx);
  CHECK(d.box.y1 == Approx(-10.25f).margin(0.25f));
  CHECK(d.box.x2 == kBoxMaxPx);
  CHECK(d.box.y2 == 640.0f);
  CHECK(d.confidence == 1.0f);
}

TEST_CASE("keyframes that cannot be stored are rejected by name", "[storage][codec]") {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_WITH(encode_keyframe(one_object(Box{nan, 0, 1, 1}, 0.5f)), Catch::Contains("box"));
  CHECK_THROWS_WITH(encode_keyframe(one_object(Box{0, 0, 1, 1}, nan)), Catch::Contains("confidence"));
  Keyframe bad_class = one_object(Box{0, 0, 1, 1}, 0.5f);
  bad_class.scene.objects[0].class_id = -1;
  CHECK_THROWS_AS(encode_keyframe(bad_class), std::invalid_argument);
  bad_class.scene.objects[0].class_id = 256;
  CHECK_THROWS_WITH(encode_keyframe(bad_class), Catch::Contains("256"));
  Keyframe bad_time;
  bad_time.timestamp_s = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(encode_keyframe(bad_time), Catch::Contains("timestamp"));
  Keyframe bad_pose;
  bad_pose.T_world_body = Pose{0, nan, 0, 0};
  CHECK_THROWS_WITH(encode_keyframe(bad_pose), Catch::Contains("pose"));
}

TEST_CASE("a payload that does not add up is reported as corrupt", "[storage][codec]") {
  const std::vector<std::uint8_t> good = encode_keyframe(grid_keyframe(2, 3));
  auto expect_corrupt = [](const std::vector<std::uint8_t>& bytes, const std::string& words) {
    try {
      decode(bytes);
      FAIL("decoded a bad payload");
    } catch (const StoreError& e) {
      CHECK(e.kind == StoreError::Kind::corrupt);
      CHECK_THAT(e.what(), Catch::Contains(words));
    }
  };
  expect_corrupt(std::vector<std::uint8_t>(good.begin(), good.begin() + 5), "too short");
  expect_corrupt(std::vector<std::uint8_t>(good.begin(), good.end() - 1), "3 objects");
  std::vector<std::uint8_t> extra = good;
  extra.push_back(0);
  expect_corrupt(extra, "3 objects");
  std::vector<std::uint8_t> flags = good;
  flags[0] = 0x80;
  expect_corrupt(flags, "flag");
}
