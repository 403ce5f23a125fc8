#pragma once
// Reading a whole keyframes.bin: the header must be ours; a damaged record is skipped and the
// scan resynchronises on the next whole record that verifies; a damaged end is a torn tail.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "semvtr/core/types.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr::detail {

struct KeyframeScan {
  std::vector<Keyframe> keyframes;           // every whole record that verifies, in file order
  std::vector<std::int64_t> record_numbers;  // per keyframe, its number as written (thumbnail name)
  std::vector<DamagedRange> damaged;         // skipped stretches with whole records after them
  std::optional<std::string> torn_tail;      // what was dropped at the end and why (names the file)
  std::int64_t torn_offset = -1;             // byte offset of the first dropped byte
};

// Throws StoreError(corrupt) when the header is foreign or of an unsupported version.
// A header cut short (a prefix of ours) counts as a torn tail at offset 0.
KeyframeScan scan_keyframe_file(const std::vector<std::uint8_t>& bytes, const std::string& file_name);

}  // namespace semvtr::detail
