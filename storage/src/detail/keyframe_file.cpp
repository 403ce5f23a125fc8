#include "detail/keyframe_file.hpp"

#include <algorithm>
#include <cmath>

#include "detail/little_endian.hpp"
#include "semvtr/storage/keyframe_codec.hpp"

namespace semvtr::detail {
namespace {

// The largest payload a valid record can have: flags, timestamp, pose, heading, altitude, count,
// objects.
constexpr std::size_t kMaxPayload = 1 + 8 + 32 + 8 + 8 + 2 + 10 * kMaxObjectsPerKeyframe;
constexpr std::size_t kMinPayload = 1 + 8 + 2;

[[noreturn]] void foreign(const std::string& file_name, const std::string& what) {
  throw StoreError(StoreError::Kind::corrupt, file_name + ": " + what);
}

// True when the header is whole; false when the file is a prefix of a header (torn).
bool check_header(const std::vector<std::uint8_t>& bytes, const std::string& file_name) {
  const std::vector<std::uint8_t> ours = keyframe_file_header();
  const std::size_t n = std::min(bytes.size(), sizeof kKeyframeFileMagic);
  if (!std::equal(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n), ours.begin()))
    foreign(file_name, "not a semvtr keyframe file (expected magic \"SVTRKF01\")");
  if (bytes.size() < kKeyframeFileHeaderSize) return false;
  const std::uint32_t version = get_u32(bytes.data() + 8);
  if (version != kKeyframeFileVersion)
    foreign(file_name, "keyframe file version " + std::to_string(version) + " is not supported (this build reads " +
                           std::to_string(kKeyframeFileVersion) + ")");
  return true;
}

// Why the record at `offset` cannot be used, or empty when it decodes into `out`. `record_size`
// is the size its header claims once that is known to fit in the file.
std::string try_record(const std::vector<std::uint8_t>& bytes, std::size_t offset, Keyframe& out,
                       std::size_t& record_size) {
  const std::size_t left = bytes.size() - offset;
  if (left < kRecordHeaderSize) return "is truncated inside its 8-byte header";
  const std::uint32_t length = get_u32(bytes.data() + offset);
  if (length < kMinPayload || length > kMaxPayload) return "has an impossible length " + std::to_string(length);
  if (left - kRecordHeaderSize < length)
    return "is truncated (" + std::to_string(length) + "-byte payload, " + std::to_string(left - kRecordHeaderSize) +
           " bytes present)";
  record_size = kRecordHeaderSize + length;
  const std::uint8_t* payload = bytes.data() + offset + kRecordHeaderSize;
  if (crc32(payload, length) != get_u32(bytes.data() + offset + 4)) return "fails its CRC check";
  try {
    out = decode_keyframe(payload, length);
  } catch (const StoreError& e) {
    return std::string("does not decode (") + e.what() + ")";
  }
  return {};
}

// O(1): whether a record header at `offset` has a length that fits in the file and equals what
// its payload's flags and object count imply. Screens resync candidates before their CRC.
bool plausible_record(const std::vector<std::uint8_t>& bytes, std::size_t offset) {
  if (bytes.size() - offset < kRecordHeaderSize + kMinPayload) return false;
  const std::uint32_t length = get_u32(bytes.data() + offset);
  if (length < kMinPayload || length > bytes.size() - offset - kRecordHeaderSize) return false;
  return implied_payload_size(bytes.data() + offset + kRecordHeaderSize, length) == length;
}

// The first offset from `from` on where a whole record verifies and decodes (into `out`).
// Requiring the CRC and the decoding makes a false resynchronisation on stray bytes rare.
std::optional<std::size_t> next_record(const std::vector<std::uint8_t>& bytes, std::size_t from, Keyframe& out,
                                       std::size_t& record_size) {
  for (std::size_t p = from; p < bytes.size(); ++p)
    if (plausible_record(bytes, p) && try_record(bytes, p, out, record_size).empty()) return p;
  return std::nullopt;
}

// How many records the skipped bytes [from, to) held: exact when the damaged record's length
// still holds and lengths chain from it onto `to`, else the bytes over the mean record size.
std::int64_t records_in(const std::vector<std::uint8_t>& bytes, std::size_t from, std::size_t to,
                        double mean_record_size) {
  std::int64_t links = 0;
  for (std::size_t p = from; p + kRecordHeaderSize <= to;) {
    const std::uint32_t length = get_u32(bytes.data() + p);
    if (length < kMinPayload || length > kMaxPayload) break;
    p += kRecordHeaderSize + length;
    ++links;
    if (p == to) return links;
  }
  return std::max<std::int64_t>(1, std::llround(static_cast<double>(to - from) / mean_record_size));
}

// A bad record found by the scan: skipped up to `resync`, or (resync == 0) the torn tail.
struct BadRecord {
  std::size_t offset = 0;
  std::size_t resync = 0;
  std::size_t keyframes_before = 0;
  std::string problem;
  bool mid_file = false;  // its header claims a size with whole bytes after it
};

std::string plural(std::int64_t n, const std::string& word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

DamagedRange damaged_range(const std::vector<std::uint8_t>& bytes, const BadRecord& bad, std::int64_t record,
                           double mean_record_size, const std::string& file_name) {
  DamagedRange d;
  d.offset = static_cast<std::int64_t>(bad.offset);
  d.size = static_cast<std::int64_t>(bad.resync - bad.offset);
  d.first_record = record;
  d.records_lost = records_in(bytes, bad.offset, bad.resync, mean_record_size);
  d.message = file_name + ": record " + std::to_string(record) + " at byte " + std::to_string(bad.offset) + " " +
              bad.problem + "; " + plural(d.size, "byte") + " skipped (" + plural(d.records_lost, "record") +
              " lost), resynchronised at byte " + std::to_string(bad.resync);
  return d;
}

std::string tail_message(const std::vector<std::uint8_t>& bytes, const BadRecord& bad, std::int64_t record,
                         std::size_t kept, const std::string& file_name) {
  return file_name + ": record " + std::to_string(record) + " at byte " + std::to_string(bad.offset) + " " +
         bad.problem + (bad.mid_file ? " in the middle of the file" : "") + "; " +
         std::to_string(bytes.size() - bad.offset) + " bytes from there on dropped, " + std::to_string(kept) +
         " keyframes kept";
}

// Numbers the keyframes as written, counting the records each skipped stretch held, and words
// the findings.
void number_records(KeyframeScan& scan, const std::vector<BadRecord>& bad_records,
                    const std::vector<std::uint8_t>& bytes, std::size_t verified_bytes, const std::string& file_name) {
  const double mean_record_size =
      static_cast<double>(verified_bytes) / static_cast<double>(std::max<std::size_t>(1, scan.keyframes.size()));
  std::int64_t record = 0;
  std::size_t k = 0;
  for (const BadRecord& bad : bad_records) {
    for (; k < bad.keyframes_before; ++k) scan.record_numbers.push_back(record++);
    if (bad.resync == 0) {
      scan.torn_offset = static_cast<std::int64_t>(bad.offset);
      scan.torn_tail = tail_message(bytes, bad, record, scan.keyframes.size(), file_name);
    } else {
      scan.damaged.push_back(damaged_range(bytes, bad, record, mean_record_size, file_name));
      record += scan.damaged.back().records_lost;
    }
  }
  for (; k < scan.keyframes.size(); ++k) scan.record_numbers.push_back(record++);
}

}  // namespace

KeyframeScan scan_keyframe_file(const std::vector<std::uint8_t>& bytes, const std::string& file_name) {
  KeyframeScan scan;
  if (!check_header(bytes, file_name)) {
    scan.torn_offset = 0;
    scan.torn_tail = file_name + ": the file header is truncated (" + std::to_string(bytes.size()) + " of " +
                     std::to_string(kKeyframeFileHeaderSize) + " bytes); no keyframes";
    return scan;
  }
  std::vector<BadRecord> bad_records;
  std::size_t offset = kKeyframeFileHeaderSize;
  std::size_t verified_bytes = 0;
  while (offset < bytes.size()) {
    Keyframe keyframe;
    std::size_t record_size = 0;
    std::string problem = try_record(bytes, offset, keyframe, record_size);
    if (!problem.empty()) {
      BadRecord bad{offset, 0, scan.keyframes.size(), std::move(problem),
                    record_size > 0 && offset + record_size < bytes.size()};
      const std::optional<std::size_t> resync = next_record(bytes, offset + 1, keyframe, record_size);
      bad.resync = resync.value_or(0);
      bad_records.push_back(std::move(bad));
      if (!resync) break;
      offset = *resync;
    }
    scan.keyframes.push_back(std::move(keyframe));
    verified_bytes += record_size;
    offset += record_size;
  }
  number_records(scan, bad_records, bytes, verified_bytes, file_name);
  return scan;
}

}  // namespace semvtr::detail
