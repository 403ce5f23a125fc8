// The keyframe record codec (keyframe_codec.hpp) both ways: a payload that decodes encodes back
// to the same bytes; a keyframe made of fuzz numbers is refused exactly when it is not storable,
// and otherwise decodes back within the documented quantisation.

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "fuzz_support.hpp"
#include "semvtr/core/coco.hpp"
#include "semvtr/storage/keyframe_codec.hpp"

namespace {

using namespace semvtr;

void check_decode(const std::uint8_t* data, std::size_t size) {
  Keyframe k;
  try {
    k = decode_keyframe(data, size);
  } catch (const StoreError& e) {
    FUZZ_CHECK(e.kind == StoreError::Kind::corrupt);
    return;
  }
  const std::vector<std::uint8_t> again = encode_keyframe(k);
  FUZZ_CHECK(again.size() == size && std::equal(again.begin(), again.end(), data));
  const std::vector<std::uint8_t> record = encode_record(k);
  FUZZ_CHECK(record.size() == kRecordHeaderSize + size);
  FUZZ_CHECK(std::equal(again.begin(), again.end(), record.begin() + kRecordHeaderSize));
}

template <class T> T number(fuzz::Input& in) {
  T v{};
  const auto bytes = in.take(sizeof v);
  std::memcpy(&v, bytes.data(), bytes.size());
  return v;
}

Keyframe keyframe_of(fuzz::Input& in) {
  Keyframe k;
  const std::uint8_t flags = in.u8();
  k.timestamp_s = number<double>(in);
  if (flags & 1) k.T_world_body = Pose{number<double>(in), number<double>(in), number<double>(in), number<double>(in)};
  if (flags & 2) k.heading_rad = number<double>(in);
  if (flags & 4) k.altitude_m = number<double>(in);
  if (flags & 8) k.odometer_m = number<double>(in);
  while (!in.empty()) {
    Detection d;
    d.class_id = number<std::int16_t>(in);
    d.confidence = number<float>(in);
    d.box = {number<float>(in), number<float>(in), number<float>(in), number<float>(in)};
    k.scene.objects.push_back(d);
  }
  return k;
}

bool storable(const Keyframe& k) {
  bool ok = std::isfinite(k.timestamp_s) && (!k.heading_rad || std::isfinite(*k.heading_rad)) &&
            (!k.altitude_m || std::isfinite(*k.altitude_m)) && (!k.odometer_m || std::isfinite(*k.odometer_m));
  if (const auto& p = k.T_world_body)
    ok = ok && std::isfinite(p->x) && std::isfinite(p->y) && std::isfinite(p->z) && std::isfinite(p->yaw);
  for (const Detection& d : k.scene.objects)
    ok = ok && d.class_id >= 0 && d.class_id <= 255 && std::isfinite(d.confidence) && std::isfinite(d.box.x1) &&
         std::isfinite(d.box.y1) && std::isfinite(d.box.x2) && std::isfinite(d.box.y2);
  return ok;
}

bool near(float decoded, float original, float lo, float hi, float tolerance) {
  return std::abs(decoded - std::clamp(original, lo, hi)) <= tolerance;
}

void check_object(const Detection& out, const Detection& in) {
  FUZZ_CHECK(out.class_id == in.class_id && out.class_name == coco_class_name(in.class_id));
  FUZZ_CHECK(near(out.confidence, in.confidence, 0, 1, 0.5f / 255 + 1e-6f));
  for (const auto& [o, i] :
       {std::pair{out.box.x1, in.box.x1}, {out.box.y1, in.box.y1}, {out.box.x2, in.box.x2}, {out.box.y2, in.box.y2}})
    FUZZ_CHECK(near(o, i, kBoxMinPx, kBoxMaxPx, 0.25f + 1e-3f));  // + float rounding of v + 2048
}

void check_encode(fuzz::Input& in) {
  const Keyframe k = keyframe_of(in);
  std::vector<std::uint8_t> payload;
  try {
    payload = encode_keyframe(k);
  } catch (const std::invalid_argument&) {
    FUZZ_CHECK(!storable(k));
    return;
  }
  FUZZ_CHECK(storable(k));
  const Keyframe out = decode_keyframe(payload.data(), payload.size());
  FUZZ_CHECK(out.timestamp_s == k.timestamp_s && out.T_world_body == k.T_world_body &&
             out.heading_rad == k.heading_rad && out.altitude_m == k.altitude_m && out.odometer_m == k.odometer_m);
  FUZZ_CHECK(out.scene.objects.size() == k.scene.objects.size());
  for (std::size_t i = 0; i < k.scene.objects.size(); ++i) check_object(out.scene.objects[i], k.scene.objects[i]);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check_decode(data, size);
  fuzz::Input in(data, size);
  check_encode(in);
  return 0;
}
