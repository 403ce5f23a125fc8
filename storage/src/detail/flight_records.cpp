#include "detail/flight_records.hpp"

#include <algorithm>
#include <system_error>

#include "detail/little_endian.hpp"
#include "semvtr/storage/keyframe_codec.hpp"
#include "semvtr/storage/store_error.hpp"

namespace semvtr::detail {
namespace {

bool known_type(std::uint8_t type) { return type >= 1 && type <= static_cast<std::uint8_t>(FlightRecordType::heatmap); }

}  // namespace

FlightRecords::FlightRecords(const std::filesystem::path& file) : path_(file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw StoreError(StoreError::Kind::not_found, file.string() + ": no such flight file");
  size_ = std::filesystem::file_size(file, ec);
  in_.open(file, std::ios::binary);
  if (!in_ || ec) throw StoreError(StoreError::Kind::io, file.string() + ": cannot be opened for reading");
  std::vector<std::uint8_t> header(16);
  const std::vector<std::uint8_t> ours = flight_file_header();
  if (!read(header.data(), header.size()) || !std::equal(ours.begin(), ours.begin() + 8, header.begin()))
    throw StoreError(StoreError::Kind::corrupt,
                     file.string() + ": not a semvtr flight file (expected magic \"SVTRFL01\")");
  if (get_u32(header.data() + 8) != kFlightFileVersion)
    throw StoreError(StoreError::Kind::corrupt, file.string() + ": flight file version " +
                                                    std::to_string(get_u32(header.data() + 8)) + " is not supported");
}

bool FlightRecords::read(std::uint8_t* out, std::size_t n) {
  in_.read(reinterpret_cast<char*>(out), static_cast<std::streamsize>(n));
  const auto got = static_cast<std::size_t>(in_.gcount());
  offset_ += got;
  return got == n;
}

void FlightRecords::torn(const std::string& what) {
  ended_ = true;
  problems_.push_back(path_.string() + ": the record at byte " + what);
}

std::optional<FlightRecord> FlightRecords::next() {
  while (!ended_) {
    const std::uint64_t at = offset_;
    std::uint8_t head[kRecordHeaderSize];
    if (!read(head, sizeof head)) {
      if (offset_ == at) return std::nullopt;  // the clean end
      torn(std::to_string(at) + " is truncated inside its header; the flight ends there");
      break;
    }
    const std::uint32_t length = get_u32(head);
    if (length < 1 || length > kMaxFlightPayload || length > size_ - offset_) {
      const bool cut = length >= 1 && length <= kMaxFlightPayload;
      torn(std::to_string(at) +
           (cut ? " is truncated (" + std::to_string(length) + "-byte payload, " + std::to_string(size_ - offset_) +
                      " bytes present)"
                : " has an impossible length " + std::to_string(length)) +
           "; the flight ends there");
      break;
    }
    FlightRecord record{FlightRecordType::header, std::vector<std::uint8_t>(length), at};
    if (!read(record.payload.data(), length)) {
      torn(std::to_string(at) + " could not be read whole; the flight ends there");
      break;
    }
    if (crc32(record.payload.data(), length) != get_u32(head + 4) || !known_type(record.payload[0])) {
      problems_.push_back(path_.string() + ": the record at byte " + std::to_string(at) +
                          " fails its CRC check (or is of an unknown type); skipped (" +
                          std::to_string(length + kRecordHeaderSize) + " bytes)");
      continue;
    }
    record.type = static_cast<FlightRecordType>(record.payload[0]);
    return record;
  }
  return std::nullopt;
}

void FlightRecords::seek(std::uint64_t offset) {
  in_.clear();
  in_.seekg(static_cast<std::streamoff>(offset));
  offset_ = offset;
  ended_ = !in_ || offset > size_;
}

void FlightRecords::undecodable(const FlightRecord& record, const std::string& why) {
  problems_.push_back(path_.string() + ": the record at byte " + std::to_string(record.offset) + " does not decode (" +
                      why + "); skipped");
}

}  // namespace semvtr::detail
