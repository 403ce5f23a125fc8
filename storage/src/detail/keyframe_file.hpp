#pragma once
// Reading a whole keyframes.bin: the header must be ours, the records are kept up to the first
// torn or corrupt one.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "semvtr/core/types.hpp"

namespace semvtr::detail {

struct KeyframeScan {
  std::vector<Keyframe> keyframes;       // every whole, valid record before the first bad one
  std::optional<std::string> torn_tail;  // what was dropped and why (names the file)
  std::int64_t torn_offset = -1;         // byte offset of the first dropped byte
};

// Throws StoreError(corrupt) when the header is foreign or of an unsupported version.
// A header cut short (a prefix of ours) counts as a torn tail at offset 0.
KeyframeScan scan_keyframe_file(const std::vector<std::uint8_t>& bytes, const std::string& file_name);

}  // namespace semvtr::detail
