#pragma once
// The on-disk keyframe format (keyframes.bin), exposed for tests and benchmarks.
//
// File:    header, then records back to back. All integers little-endian.
//   header  16 bytes: magic "SVTRKF01", u32 version (1), u32 reserved (0)
//   record  u32 payload length, u32 CRC32 (IEEE, as zlib) of the payload, payload
// Payload (version 1):
//   u8  flags          bit 0: a pose follows; bit 1: a heading; bit 2: an altitude; bit 3: an
//                      odometer reading (files without it read as before); others 0
//   f64 timestamp_s
//   4 x f64 pose       x, y, z, yaw; only when flags bit 0 is set
//   f64 heading_rad    the vehicle's own yaw estimate; only when flags bit 1 is set
//   f64 altitude_m     the vehicle's own altitude estimate; only when flags bit 2 is set
//   f64 odometer_m     the vehicle's own path length since the teach began; only when bit 3 is set
//   u16 object count
//   per object, 10 bytes:
//     u8  class id      COCO id; the name is not stored, decoding fills coco_class_name(id)
//     u8  confidence    round(c * 255), so decoding is off by at most 0.5 / 255
//     4 x u16 box       x1, y1, x2, y2 as round((v + 2048) * 2): half-pixel steps, so decoding
//                       is off by at most 0.25 px; values clamp to [-2048, 30719.5] px
// A keyframe of 8 objects with a pose takes 8 + 123 = 131 bytes on disk, 147 with a heading and
// an altitude too, 155 with an odometer reading (the paper's budget: 160).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "semvtr/core/types.hpp"
#include "semvtr/storage/store_error.hpp"

namespace semvtr {

inline constexpr char kKeyframeFileMagic[8] = {'S', 'V', 'T', 'R', 'K', 'F', '0', '1'};
inline constexpr std::uint32_t kKeyframeFileVersion = 1;
inline constexpr std::size_t kKeyframeFileHeaderSize = 16;
inline constexpr std::size_t kRecordHeaderSize = 8;  // u32 length + u32 CRC32
inline constexpr std::size_t kMaxObjectsPerKeyframe = 65535;
inline constexpr float kBoxMinPx = -2048.0f;  // smallest storable box coordinate
inline constexpr float kBoxMaxPx = 30719.5f;  // largest storable box coordinate

// The payload of one record (without the length and CRC). Throws std::invalid_argument for a
// keyframe that cannot be stored: a non-finite number, a class id outside 0..255, or more than
// kMaxObjectsPerKeyframe objects.
std::vector<std::uint8_t> encode_keyframe(const Keyframe& keyframe);
// Decodes one payload. Throws StoreError(corrupt) with a message saying what is wrong.
Keyframe decode_keyframe(const std::uint8_t* data, std::size_t size);
// The payload size that a payload's flags and object count imply, or 0 when its flags are
// unknown or `size` is too short to hold them: lets a scanner reject a candidate record in O(1).
std::size_t implied_payload_size(const std::uint8_t* data, std::size_t size);
// A whole record: length, CRC32 and payload, ready to append.
std::vector<std::uint8_t> encode_record(const Keyframe& keyframe);
// The 16-byte file header.
std::vector<std::uint8_t> keyframe_file_header();

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32): crc32("123456789") == 0xCBF43926.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size);

}  // namespace semvtr
