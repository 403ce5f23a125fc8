#pragma once
// Reading a flight file record by record, without holding it: the file header must be ours; a
// record whose CRC fails is skipped when its length still points at a whole record, else the
// flight ends there (a torn tail). What was skipped or dropped is told in problems().

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "detail/flight_codec.hpp"

namespace semvtr::detail {

struct FlightRecord {
  FlightRecordType type;
  std::vector<std::uint8_t> payload;  // its first byte is the type
  std::uint64_t offset = 0;           // of its length field in the file
};

class FlightRecords {
 public:
  // Throws StoreError: not_found, io, or corrupt (not a flight file, another version).
  explicit FlightRecords(const std::filesystem::path& file);
  // The next record whose CRC verifies and whose type is known, or nullopt at the end.
  std::optional<FlightRecord> next();
  // Goes on reading at byte `offset` (a record's start, from an earlier FlightRecord::offset).
  void seek(std::uint64_t offset);
  // Notes a record that verified but does not decode (it is then skipped).
  void undecodable(const FlightRecord& record, const std::string& why);
  const std::vector<std::string>& problems() const { return problems_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  bool read(std::uint8_t* out, std::size_t n);
  void torn(const std::string& what);

  std::filesystem::path path_;
  std::ifstream in_;
  std::uint64_t offset_ = 0, size_ = 0;
  bool ended_ = false;
  std::vector<std::string> problems_;
};

}  // namespace semvtr::detail
