#pragma once
// The payloads of a flight's records (flight.hpp), bit for bit: f64 and f32 as stored, so that a
// decoded tick equals the one encoded. Decoding throws StoreError(corrupt) saying what is wrong.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "semvtr/storage/flight.hpp"

namespace semvtr::detail {

enum class FlightRecordType : std::uint8_t { header = 1, keyframe = 2, tick = 3, image = 4, end = 5, heatmap = 6 };

inline constexpr char kFlightFileMagic[8] = {'S', 'V', 'T', 'R', 'F', 'L', '0', '1'};
inline constexpr std::uint32_t kFlightFileVersion = 1;
inline constexpr std::size_t kMaxFlightPayload = std::size_t(64) << 20;  // a JPEG at most
inline constexpr int kMaxHeatmapSide = 4096;                             // rows or columns of a heatmap record

std::vector<std::uint8_t> flight_file_header();
// A record ready to append: u32 length, u32 CRC32, payload.
std::vector<std::uint8_t> framed(const std::vector<std::uint8_t>& payload);

std::vector<std::uint8_t> encode_header(const FlightHeader& header);
std::vector<std::uint8_t> encode_route_keyframe(const Keyframe& keyframe);
std::vector<std::uint8_t> encode_tick(const FlightTick& tick);
std::vector<std::uint8_t> encode_image(double t_s, const std::vector<std::uint8_t>& jpeg);
std::vector<std::uint8_t> encode_end(const FlightEnd& end);
// Cells outside 0..1 are clamped; throws std::invalid_argument for a side over kMaxHeatmapSide.
std::vector<std::uint8_t> encode_heatmap(const FlightHeatmap& heatmap);

// Each takes a payload whose first byte is its type.
FlightHeader decode_header(const std::vector<std::uint8_t>& payload);
Keyframe decode_route_keyframe(const std::vector<std::uint8_t>& payload);
FlightTick decode_tick(const std::vector<std::uint8_t>& payload);
double decode_image_time(const std::vector<std::uint8_t>& payload);
std::vector<std::uint8_t> decode_image_jpeg(const std::vector<std::uint8_t>& payload);
FlightEnd decode_end(const std::vector<std::uint8_t>& payload);
FlightHeatmap decode_heatmap(const std::vector<std::uint8_t>& payload);
// The tick index and t_s of a heatmap record, without its cells.
std::pair<std::int64_t, double> decode_heatmap_time(const std::vector<std::uint8_t>& payload);

}  // namespace semvtr::detail
