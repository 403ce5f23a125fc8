#include "semvtr/storage/keyframe_codec.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "detail/little_endian.hpp"
#include "semvtr/core/coco.hpp"

namespace semvtr {
namespace {

using detail::ByteReader;

constexpr std::uint8_t kFlagPose = 0x01;
constexpr std::uint8_t kFlagHeading = 0x02;   // the vehicle's own yaw estimate follows the pose
constexpr std::uint8_t kFlagAltitude = 0x04;  // then its own altitude estimate
constexpr std::uint8_t kFlagOdometer = 0x08;  // then its own path length since the teach began
constexpr std::uint8_t kKnownFlags = kFlagPose | kFlagHeading | kFlagAltitude | kFlagOdometer;

// The optional numbers after the pose, in file order: each present when its flag is set.
struct OptionalScalar {
  std::uint8_t flag;
  std::optional<double> Keyframe::*field;
  const char* what;
};
constexpr std::array<OptionalScalar, 3> kScalars = {{{kFlagHeading, &Keyframe::heading_rad, "heading"},
                                                     {kFlagAltitude, &Keyframe::altitude_m, "altitude"},
                                                     {kFlagOdometer, &Keyframe::odometer_m, "odometer"}}};

std::uint8_t flags_of(const Keyframe& k) {
  std::uint8_t flags = k.T_world_body ? kFlagPose : 0;
  for (const auto& s : kScalars)
    if (k.*s.field) flags |= s.flag;
  return flags;
}

std::size_t head_size(std::uint8_t flags) {
  std::size_t n = 1 + 8 + (flags & kFlagPose ? 32 : 0);
  for (const auto& s : kScalars)
    if (flags & s.flag) n += 8;
  return n;
}
constexpr std::size_t kObjectBytes = 10;

// Round half up of a non-negative value: bounded by half a step like lround, without its call
// (and the stored files' rounding, which lround's would change at a float's last bit).
std::uint16_t quantise_px(float v) {
  const float clamped = std::fmin(std::fmax(v, kBoxMinPx), kBoxMaxPx);
  // NOLINTNEXTLINE(bugprone-incorrect-roundings)
  return static_cast<std::uint16_t>((clamped - kBoxMinPx) * 2.0f + 0.5f);
}
float dequantise_px(std::uint16_t q) { return static_cast<float>(q) * 0.5f + kBoxMinPx; }

std::uint8_t quantise_confidence(float c) {
  // NOLINTNEXTLINE(bugprone-incorrect-roundings): non-negative too
  return static_cast<std::uint8_t>(std::fmin(std::fmax(c, 0.0f), 1.0f) * 255.0f + 0.5f);
}

void require_finite(double v, const char* what) {
  if (!std::isfinite(v)) throw std::invalid_argument(std::string("keyframe ") + what + " is not finite");
}

bool is_finite(const Pose& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.yaw);
}

void check_storable(const Keyframe& k) {
  require_finite(k.timestamp_s, "timestamp");
  if (k.T_world_body && !is_finite(*k.T_world_body)) throw std::invalid_argument("keyframe pose is not finite");
  for (const auto& s : kScalars)
    if (k.*s.field) require_finite(*(k.*s.field), s.what);
  if (k.scene.objects.size() > kMaxObjectsPerKeyframe)
    throw std::invalid_argument("keyframe has " + std::to_string(k.scene.objects.size()) + " objects, at most " +
                                std::to_string(kMaxObjectsPerKeyframe) + " can be stored");
  for (const Detection& d : k.scene.objects) {
    if (d.class_id < 0 || d.class_id > 255)
      throw std::invalid_argument("class id " + std::to_string(d.class_id) + " is outside 0..255");
    require_finite(d.confidence, "confidence");
    for (float v : {d.box.x1, d.box.y1, d.box.x2, d.box.y2}) require_finite(v, "box");
  }
}

[[noreturn]] void corrupt(const std::string& what) {
  throw StoreError(StoreError::Kind::corrupt, "keyframe record: " + what);
}

Detection decode_object(ByteReader& in) {
  Detection d;
  d.class_id = in.u8();
  d.class_name = std::string(coco_class_name(d.class_id));
  d.confidence = static_cast<float>(in.u8()) / 255.0f;
  d.box.x1 = dequantise_px(in.u16());
  d.box.y1 = dequantise_px(in.u16());
  d.box.x2 = dequantise_px(in.u16());
  d.box.y2 = dequantise_px(in.u16());
  return d;
}

std::size_t payload_size(const Keyframe& k) {
  return head_size(flags_of(k)) + 2 + kObjectBytes * k.scene.objects.size();
}

// Writes the payload of `k` at `out`, which has payload_size(k) bytes.
void write_payload(const Keyframe& k, std::uint8_t* out) {
  detail::ByteWriter w(out);
  w.u8(flags_of(k));
  w.f64(k.timestamp_s);
  if (const auto& p = k.T_world_body) {
    w.f64(p->x);
    w.f64(p->y);
    w.f64(p->z);
    w.f64(p->yaw);
  }
  for (const auto& s : kScalars)
    if (k.*s.field) w.f64(*(k.*s.field));
  w.u16(static_cast<std::uint16_t>(k.scene.objects.size()));
  for (const Detection& d : k.scene.objects) {
    w.u8(static_cast<std::uint8_t>(d.class_id));
    w.u8(quantise_confidence(d.confidence));
    w.u16(quantise_px(d.box.x1));
    w.u16(quantise_px(d.box.y1));
    w.u16(quantise_px(d.box.x2));
    w.u16(quantise_px(d.box.y2));
  }
}

// Slicing-by-8 tables: t[0] is the classic byte table, t[k] advances k more zero bytes.
using CrcTables = std::array<std::array<std::uint32_t, 256>, 8>;

constexpr CrcTables make_crc_tables() {
  CrcTables t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][i] = c;
  }
  for (std::size_t k = 1; k < 8; ++k)
    for (std::size_t i = 0; i < 256; ++i) t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xFFu];
  return t;
}

}  // namespace

std::vector<std::uint8_t> encode_keyframe(const Keyframe& k) {
  check_storable(k);
  std::vector<std::uint8_t> out(payload_size(k));
  write_payload(k, out.data());
  return out;
}

Keyframe decode_keyframe(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  Keyframe k;
  const std::uint8_t flags = in.u8();
  if (flags & ~kKnownFlags) corrupt("unknown flag bits in flags byte " + std::to_string(flags));
  k.timestamp_s = in.f64();
  if (flags & kFlagPose) {
    Pose p;
    p.x = in.f64();
    p.y = in.f64();
    p.z = in.f64();
    p.yaw = in.f64();
    k.T_world_body = p;
  }
  for (const auto& s : kScalars)
    if (flags & s.flag) k.*s.field = in.f64();
  const std::size_t count = in.u16();
  if (!in.ok()) corrupt("payload of " + std::to_string(size) + " bytes is too short for its header");
  if (in.remaining() != count * kObjectBytes)
    corrupt("payload says " + std::to_string(count) + " objects but holds " + std::to_string(in.remaining()) +
            " bytes for them");
  if (!std::isfinite(k.timestamp_s)) corrupt("timestamp is not finite");
  if (k.T_world_body && !is_finite(*k.T_world_body)) corrupt("pose is not finite");
  for (const auto& s : kScalars)
    if (k.*s.field && !std::isfinite(*(k.*s.field))) corrupt(std::string(s.what) + " is not finite");
  k.scene.objects.reserve(count);
  for (std::size_t i = 0; i < count; ++i) k.scene.objects.push_back(decode_object(in));
  return k;
}

std::size_t implied_payload_size(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || (data[0] & ~kKnownFlags)) return 0;
  const std::size_t head = head_size(data[0]);
  if (size < head + 2) return 0;
  const std::size_t count = std::size_t{data[head]} | std::size_t{data[head + 1]} << 8;
  return head + 2 + kObjectBytes * count;
}

std::vector<std::uint8_t> encode_record(const Keyframe& k) {
  check_storable(k);
  const std::size_t length = payload_size(k);
  std::vector<std::uint8_t> out(kRecordHeaderSize + length);
  write_payload(k, out.data() + kRecordHeaderSize);
  detail::ByteWriter header(out.data());
  header.u32(static_cast<std::uint32_t>(length));
  header.u32(crc32(out.data() + kRecordHeaderSize, length));
  return out;
}

std::vector<std::uint8_t> keyframe_file_header() {
  std::vector<std::uint8_t> out(kKeyframeFileHeaderSize, 0);
  std::copy(std::begin(kKeyframeFileMagic), std::end(kKeyframeFileMagic), out.begin());
  detail::ByteWriter(out.data() + sizeof kKeyframeFileMagic).u32(kKeyframeFileVersion);
  return out;
}

std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  static constexpr CrcTables t = make_crc_tables();
  std::uint32_t c = 0xFFFFFFFFu;
  for (; size >= 8; size -= 8, data += 8) {
    const std::uint32_t lo = detail::get_u32(data) ^ c;
    const std::uint32_t hi = detail::get_u32(data + 4);
    c = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^ t[3][hi & 0xFF] ^
        t[2][(hi >> 8) & 0xFF] ^ t[1][(hi >> 16) & 0xFF] ^ t[0][hi >> 24];
  }
  for (; size > 0; --size, ++data) c = t[0][(c ^ *data) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

}  // namespace semvtr
