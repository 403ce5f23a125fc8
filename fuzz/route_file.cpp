// A whole keyframes.bin as the route store reads it (storage/src/detail/keyframe_file.hpp):
// only StoreError(corrupt) escapes; the keyframes kept are exactly the records outside the
// damaged stretches and before the torn tail, so that encoding them again rebuilds the file
// with those bytes cut out.

#include <algorithm>

#include "detail/keyframe_file.hpp"
#include "fuzz_support.hpp"
#include "semvtr/storage/keyframe_codec.hpp"

namespace {

using namespace semvtr;

void check_scan(const std::vector<std::uint8_t>& file) {
  detail::KeyframeScan scan;
  try {
    scan = detail::scan_keyframe_file(file, "fuzz/keyframes.bin");
  } catch (const StoreError& e) {
    FUZZ_CHECK(e.kind == StoreError::Kind::corrupt);
    return;
  }
  FUZZ_CHECK(scan.torn_tail.has_value() == (scan.torn_offset >= 0));
  const auto kept = static_cast<std::int64_t>(scan.torn_tail ? scan.torn_offset : file.size());
  FUZZ_CHECK(kept >= 0 && kept <= static_cast<std::int64_t>(file.size()));
  if (kept == 0) {  // a torn header: nothing kept
    FUZZ_CHECK(scan.keyframes.empty());
    return;
  }
  FUZZ_CHECK(scan.record_numbers.size() == scan.keyframes.size());
  FUZZ_CHECK(std::is_sorted(scan.record_numbers.begin(), scan.record_numbers.end()));
  std::vector<std::uint8_t> expected;  // the file without its damaged stretches, up to the tail
  std::int64_t from = 0;
  for (const auto& d : scan.damaged) {
    FUZZ_CHECK(d.offset >= from && d.size > 0 && d.offset + d.size <= kept);
    expected.insert(expected.end(), file.begin() + from, file.begin() + d.offset);
    from = d.offset + d.size;
  }
  expected.insert(expected.end(), file.begin() + from, file.begin() + kept);
  std::vector<std::uint8_t> again = keyframe_file_header();
  std::copy_n(file.begin() + 12, 4, again.begin() + 12);  // the reserved word: readers ignore it
  for (const Keyframe& k : scan.keyframes) {
    const auto record = encode_record(k);
    again.insert(again.end(), record.begin(), record.end());
  }
  FUZZ_CHECK(again == expected);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check_scan(std::vector<std::uint8_t>(data, data + size));
  return 0;
}
