// Damaged files: torn keyframe files, flipped bits, foreign headers, corrupt manifests.

#include <catch2/catch.hpp>

#include <sys/resource.h>

#include <chrono>
#include <csignal>

#include "semvtr/storage/route_store.hpp"
#include "store_fixtures.hpp"

using namespace semvtr;
using semvtr::test::grid_keyframe;
using semvtr::test::read_bytes;
using semvtr::test::TempDir;
using semvtr::test::write_bytes;
using semvtr::test::write_text;
namespace fs = std::filesystem;

namespace {

// A store with route "r" of keyframes with 0, 3 and 1 objects; remembers where records start.
struct SmallRoute {
  TempDir dir;
  RouteStore store{dir.path()};
  std::vector<std::size_t> record_starts;  // plus the file size at the end
  std::vector<std::uint8_t> bytes;
  fs::path file = dir.path() / "routes/r/keyframes.bin";
  fs::path manifest = dir.path() / "routes/r/manifest.json";

  SmallRoute() {
    Route route;
    route.camera = {640, 480};
    std::size_t offset = kKeyframeFileHeaderSize;
    for (int objects : {0, 3, 1}) {
      route.keyframes.push_back(grid_keyframe(objects, objects));
      record_starts.push_back(offset);
      offset += encode_record(route.keyframes.back()).size();
    }
    record_starts.push_back(offset);
    store.save("r", route, nlohmann::json::object());
    bytes = read_bytes(file);
  }
  // How many records lie wholly within the first `length` bytes.
  std::size_t whole_records(std::size_t length) const {
    std::size_t n = 0;
    while (n + 1 < record_starts.size() && record_starts[n + 1] <= length) ++n;
    return n;
  }
};

StoreError load_error(const RouteStore& store, const std::string& id) {
  try {
    store.load(id);
  } catch (const StoreError& e) {
    return e;
  }
  FAIL("load did not throw");
  return StoreError(StoreError::Kind::io, "");
}

}  // namespace

TEST_CASE("a keyframe file truncated at any offset keeps every whole record", "[storage][recovery]") {
  SmallRoute r;
  REQUIRE(r.bytes.size() == r.record_starts.back());
  for (std::size_t length = 0; length < r.bytes.size(); ++length) {
    INFO("truncated to " << length << " bytes");
    write_bytes(r.file,
                std::vector<std::uint8_t>(r.bytes.begin(), r.bytes.begin() + static_cast<std::ptrdiff_t>(length)));
    const LoadedRoute loaded = r.store.load("r");
    const std::size_t whole = r.whole_records(length);
    CHECK(loaded.route.keyframes.size() == whole);
    const bool on_boundary = length >= kKeyframeFileHeaderSize && length == r.record_starts[whole];
    CHECK(loaded.torn_tail.has_value() == !on_boundary);
    const std::int64_t expected_offset =
        length < kKeyframeFileHeaderSize ? 0 : static_cast<std::int64_t>(r.record_starts[whole]);
    CHECK(loaded.torn_offset == (on_boundary ? -1 : expected_offset));
    if (loaded.torn_tail) CHECK_THAT(*loaded.torn_tail, Catch::Contains("keyframes.bin"));
  }
}

TEST_CASE("the torn tail message names the record, its offset and what was dropped", "[storage][recovery]") {
  SmallRoute r;
  write_bytes(r.file, std::vector<std::uint8_t>(r.bytes.begin(), r.bytes.end() - 3));
  const LoadedRoute loaded = r.store.load("r");
  REQUIRE(loaded.torn_tail.has_value());
  const std::string at = "record 2 at byte " + std::to_string(r.record_starts[2]);
  CHECK_THAT(*loaded.torn_tail,
             Catch::Contains(at) && Catch::Contains("truncated") && Catch::Contains("2 keyframes kept"));
}

TEST_CASE("garbage after the last record is reported as a torn tail at its offset", "[storage][recovery]") {
  SmallRoute r;
  for (const std::vector<std::uint8_t>& garbage :
       {std::vector<std::uint8_t>{0xDE, 0xAD, 0xBE}, std::vector<std::uint8_t>(64, 0x00),
        std::vector<std::uint8_t>(300, 0xFF)}) {
    std::vector<std::uint8_t> bytes = r.bytes;
    bytes.insert(bytes.end(), garbage.begin(), garbage.end());
    write_bytes(r.file, bytes);
    const LoadedRoute loaded = r.store.load("r");
    CHECK(loaded.route.keyframes.size() == 3);
    CHECK(loaded.torn_offset == static_cast<std::int64_t>(r.bytes.size()));
    CHECK(loaded.torn_tail.has_value());
  }
}

TEST_CASE("a whole last record with a wrong CRC is dropped and reported", "[storage][recovery]") {
  SmallRoute r;
  std::vector<std::uint8_t> bytes = r.bytes;
  bytes[r.record_starts[2] + 4] ^= 0x01;  // the stored CRC
  write_bytes(r.file, bytes);
  const LoadedRoute loaded = r.store.load("r");
  CHECK(loaded.route.keyframes.size() == 2);
  CHECK(loaded.torn_offset == static_cast<std::int64_t>(r.record_starts[2]));
  CHECK_THAT(loaded.torn_tail.value_or(""), Catch::Contains("CRC") && !Catch::Contains("middle"));
}

TEST_CASE("any flipped bit in a record drops that record only", "[storage][recovery]") {
  SmallRoute r;
  const std::vector<Keyframe> all = r.store.load("r").route.keyframes;
  for (std::size_t byte = kKeyframeFileHeaderSize; byte < r.bytes.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      INFO("byte " << byte << " bit " << bit);
      std::vector<std::uint8_t> bytes = r.bytes;
      bytes[byte] ^= static_cast<std::uint8_t>(1 << bit);
      write_bytes(r.file, bytes);
      const LoadedRoute loaded = r.store.load("r");
      const std::size_t hit = r.whole_records(byte);  // the record holding the flipped byte
      std::vector<Keyframe> expected = all;
      expected.erase(expected.begin() + static_cast<std::ptrdiff_t>(hit));
      CHECK(loaded.route.keyframes == expected);
      if (hit == 2) {  // the last record: a torn tail
        CHECK(loaded.torn_offset == static_cast<std::int64_t>(r.record_starts[2]));
        CHECK(loaded.damaged.empty());
      } else {
        CHECK(loaded.torn_offset == -1);
        REQUIRE(loaded.damaged.size() == 1);
        CHECK(loaded.damaged[0].offset == static_cast<std::int64_t>(r.record_starts[hit]));
        CHECK(loaded.damaged[0].size == static_cast<std::int64_t>(r.record_starts[hit + 1] - r.record_starts[hit]));
      }
    }
  }
}

TEST_CASE("a damaged record in the middle is reported with its offset, size and where loading resumed",
          "[storage][recovery]") {
  SmallRoute r;  // records of 51, 81 and 61 bytes at 16, 67 and 148
  std::vector<std::uint8_t> bytes = r.bytes;
  bytes[r.record_starts[1] + kRecordHeaderSize + 2] ^= 0x40;  // inside record 1's timestamp
  write_bytes(r.file, bytes);
  const LoadedRoute loaded = r.store.load("r");
  CHECK(loaded.route.keyframes.size() == 2);
  CHECK_FALSE(loaded.torn_tail.has_value());
  REQUIRE(loaded.damaged.size() == 1);
  const DamagedRange& d = loaded.damaged[0];
  CHECK(d.offset == 67);
  CHECK(d.size == 81);
  CHECK(d.first_record == 1);
  CHECK(d.records_lost == 1);
  CHECK(d.message == r.file.string() +
                         ": record 1 at byte 67 fails its CRC check; 81 bytes skipped "
                         "(1 record lost), resynchronised at byte 148");
}

TEST_CASE("a zeroed stretch across several records is skipped to the next whole record", "[storage][recovery]") {
  TempDir dir;
  RouteStore store(dir.path());
  Route route;
  for (int i = 0; i < 10; ++i) route.keyframes.push_back(grid_keyframe(i, 4));  // 91 bytes each
  store.save("r", route, nlohmann::json::object());
  const fs::path file = dir.path() / "routes/r/keyframes.bin";
  std::vector<std::uint8_t> bytes = read_bytes(file);
  const std::size_t record = 91;
  REQUIRE(bytes.size() == kKeyframeFileHeaderSize + 10 * record);
  // From the middle of record 2 to the middle of record 5, as a lost disk block would.
  std::fill(bytes.begin() + 16 + 2 * 91 + 40, bytes.begin() + 16 + 5 * 91 + 50, 0);
  write_bytes(file, bytes);
  const LoadedRoute loaded = store.load("r");
  REQUIRE(loaded.route.keyframes.size() == 6);
  CHECK(loaded.route.keyframes[2].timestamp_s == route.keyframes[6].timestamp_s);
  REQUIRE(loaded.damaged.size() == 1);
  CHECK(loaded.damaged[0].offset == 16 + 2 * 91);
  CHECK(loaded.damaged[0].size == 4 * 91);
  CHECK(loaded.damaged[0].first_record == 2);
  CHECK(loaded.damaged[0].records_lost == 4);
  CHECK_FALSE(loaded.torn_tail.has_value());
}

TEST_CASE("the loader does not resynchronise on a stray record whose CRC verifies but that does not decode",
          "[storage][recovery]") {
  SmallRoute r;
  // A record with a NaN timestamp and a CRC made to match, after 3 junk bytes, before record 1.
  std::vector<std::uint8_t> stray = encode_record(grid_keyframe(5, 2));
  const std::uint8_t nan[8] = {0, 0, 0, 0, 0, 0, 0xF8, 0x7F};                        // quiet NaN, little-endian
  std::copy(std::begin(nan), std::end(nan), stray.begin() + kRecordHeaderSize + 1);  // the timestamp
  const std::uint32_t crc = crc32(stray.data() + kRecordHeaderSize, stray.size() - kRecordHeaderSize);
  for (int i = 0; i < 4; ++i) stray[4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
  stray.insert(stray.begin(), {0xFF, 0xFF, 0xFF});
  std::vector<std::uint8_t> bytes = r.bytes;
  bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(r.record_starts[1]), stray.begin(), stray.end());
  write_bytes(r.file, bytes);
  const LoadedRoute loaded = r.store.load("r");
  CHECK(loaded.route.keyframes.size() == 3);
  REQUIRE(loaded.damaged.size() == 1);
  CHECK(loaded.damaged[0].offset == static_cast<std::int64_t>(r.record_starts[1]));
  CHECK(loaded.damaged[0].size == static_cast<std::int64_t>(stray.size()));
}

TEST_CASE("damage with no whole record after it is a torn tail that says so", "[storage][recovery]") {
  SmallRoute r;
  std::vector<std::uint8_t> bytes(r.bytes.begin(), r.bytes.begin() + static_cast<std::ptrdiff_t>(r.record_starts[2]));
  bytes[r.record_starts[1] + kRecordHeaderSize + 2] ^= 0x40;  // record 1, now the last
  bytes.insert(bytes.end(), 30, 0xAB);                        // then junk
  write_bytes(r.file, bytes);
  const LoadedRoute loaded = r.store.load("r");
  CHECK(loaded.route.keyframes.size() == 1);
  CHECK(loaded.damaged.empty());
  CHECK(loaded.torn_offset == static_cast<std::int64_t>(r.record_starts[1]));
  CHECK_THAT(loaded.torn_tail.value_or(""),
             Catch::Contains("record 1") && Catch::Contains("CRC") && Catch::Contains("middle of the file"));
}

TEST_CASE("past a damaged record each keyframe keeps its own thumbnail", "[storage][recovery]") {
  TempDir dir;
  RouteStore store(dir.path());
  auto writer = store.create("t", "t", {640, 480}, nlohmann::json::object());
  for (int i = 0; i < 5; ++i) writer->append(grid_keyframe(i, 2), {0xFF, 0xD8, static_cast<std::uint8_t>(i)});
  writer->finish();
  const fs::path file = dir.path() / "routes/t/keyframes.bin";
  std::vector<std::uint8_t> bytes = read_bytes(file);
  const std::size_t record = encode_record(grid_keyframe(0, 2)).size();
  bytes[kKeyframeFileHeaderSize + record + kRecordHeaderSize + 3] ^= 0x01;  // record 1's payload
  write_bytes(file, bytes);
  REQUIRE(store.load("t").route.keyframes.size() == 4);
  CHECK(store.thumbnail("t", 0) == std::vector<std::uint8_t>{0xFF, 0xD8, 0});
  CHECK(store.thumbnail("t", 1) == std::vector<std::uint8_t>{0xFF, 0xD8, 2});
  CHECK(store.thumbnail("t", 3) == std::vector<std::uint8_t>{0xFF, 0xD8, 4});
  CHECK_FALSE(store.thumbnail("t", 4).has_value());
}

TEST_CASE("a thumbnail lookup follows a keyframe file damaged since the last lookup", "[storage][recovery]") {
  TempDir dir;
  RouteStore store(dir.path());
  auto writer = store.create("t", "t", {640, 480}, nlohmann::json::object());
  for (int i = 0; i < 3; ++i) writer->append(grid_keyframe(i, 2), {0xFF, 0xD8, static_cast<std::uint8_t>(i)});
  writer->finish();
  REQUIRE(store.thumbnail("t", 1) == std::vector<std::uint8_t>{0xFF, 0xD8, 1});
  const fs::path file = dir.path() / "routes/t/keyframes.bin";
  std::vector<std::uint8_t> bytes = read_bytes(file);
  const std::size_t record = encode_record(grid_keyframe(0, 2)).size();
  bytes[kKeyframeFileHeaderSize + record + kRecordHeaderSize + 3] ^= 0x01;  // record 1's payload
  const auto written = fs::last_write_time(file);
  write_bytes(file, bytes);  // same size, same inode: only the modification time tells
  fs::last_write_time(file, written + std::chrono::seconds(1));  // file clocks tick coarsely
  CHECK(store.thumbnail("t", 1) == std::vector<std::uint8_t>{0xFF, 0xD8, 2});
}

TEST_CASE("a foreign keyframe file is corrupt, naming the file", "[storage][recovery]") {
  SmallRoute r;
  write_text(r.file, "PK\x03\x04 this is a zip file, not keyframes");
  const StoreError e = load_error(r.store, "r");
  CHECK(e.kind == StoreError::Kind::corrupt);
  CHECK_THAT(e.what(), Catch::Contains("keyframes.bin") && Catch::Contains("not a semvtr keyframe file"));
}

TEST_CASE("a keyframe file of a newer version is refused", "[storage][recovery]") {
  SmallRoute r;
  std::vector<std::uint8_t> bytes = r.bytes;
  bytes[8] = 2;
  write_bytes(r.file, bytes);
  const StoreError e = load_error(r.store, "r");
  CHECK(e.kind == StoreError::Kind::corrupt);
  CHECK_THAT(e.what(), Catch::Contains("version 2"));
}

TEST_CASE("a missing keyframe file is corrupt", "[storage][recovery]") {
  SmallRoute r;
  fs::remove(r.file);
  const StoreError e = load_error(r.store, "r");
  CHECK(e.kind == StoreError::Kind::corrupt);
  CHECK_THAT(e.what(), Catch::Contains("keyframes.bin") && Catch::Contains("missing"));
}

TEST_CASE("a corrupt or foreign manifest is corrupt, naming the file and the problem", "[storage][recovery]") {
  SmallRoute r;
  const nlohmann::json good = nlohmann::json::parse(read_bytes(r.manifest));
  auto without = [&](const std::string& key) {
    nlohmann::json j = good;
    j.erase(key);
    return j.dump();
  };
  auto with = [&](const std::string& key, const nlohmann::json& value) {
    nlohmann::json j = good;
    j[key] = value;
    return j.dump();
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "not valid JSON"},
      {"{\"format\": \"semvtr-route\",", "not valid JSON"},
      {"{\"format\": \"semvtr-route\", \"keyframe_count\": 4809e99999999}", "not valid JSON"},  // fuzz/manifest_json
      {"[1, 2, 3]", "not an object"},
      {"{\"name\": \"someone else's file\"}", "not a route manifest"},
      {with("format", "other-app"), "not a route manifest"},
      {with("format_version", 2), "format_version 2 is not supported"},
      {with("format_version", "1"), "format_version"},
      {without("name"), "missing key \"name\""},
      {without("keyframe_count"), "missing key \"keyframe_count\""},
      {without("camera"), "missing key \"camera\""},
      {without("created_utc"), "missing key \"created_utc\""},
      {without("complete"), "missing key \"complete\""},
      {with("camera", {{"width_px", 640}}), "missing key \"camera.height_px\""},
      {with("camera", {{"width_px", -1}, {"height_px", 480}}), "camera.width_px"},
      {with("keyframe_count", "three"), "\"keyframe_count\" has the wrong type"},
      {with("keyframe_count", -3), "keyframe_count"},
      {with("config", "paper"), "\"config\" must be an object"},
  };
  for (const auto& [text, problem] : cases) {
    INFO("manifest: " << text);
    write_text(r.manifest, text);
    const StoreError e = load_error(r.store, "r");
    CHECK(e.kind == StoreError::Kind::corrupt);
    CHECK_THAT(e.what(), Catch::Contains("routes/r/manifest.json") && Catch::Contains(problem));
    CHECK_THROWS_AS(r.store.manifest("r"), StoreError);
  }
}

TEST_CASE("a route folder without a manifest is corrupt", "[storage][recovery]") {
  SmallRoute r;
  fs::remove(r.manifest);
  const StoreError e = load_error(r.store, "r");
  CHECK(e.kind == StoreError::Kind::corrupt);
  CHECK_THAT(e.what(), Catch::Contains("manifest.json") && Catch::Contains("missing"));
}

TEST_CASE("finishing a teach repairs a manifest damaged meanwhile", "[storage][recovery]") {
  TempDir dir;
  RouteStore store(dir.path());
  auto writer = store.create("t", "name", {640, 480}, nlohmann::json::object());
  writer->append(grid_keyframe(0, 2));
  write_text(dir.path() / "routes/t/manifest.json", "garbage");
  writer->finish();
  const LoadedRoute loaded = store.load("t");
  CHECK(loaded.manifest.name == "name");
  CHECK(loaded.route.keyframes.size() == 1);
}

TEST_CASE("a write that fails part-way is cut back so later appends stay loadable", "[storage][recovery]") {
  TempDir dir;
  RouteStore store(dir.path());
  auto writer = store.create("t", "t", {640, 480}, nlohmann::json::object());
  writer->append(grid_keyframe(0, 8));
  const fs::path file = dir.path() / "routes/t/keyframes.bin";
  const auto size = fs::file_size(file);
  // Let the next record get only 50 bytes onto disk, as when the disk fills up.
  rlimit saved{};
  REQUIRE(getrlimit(RLIMIT_FSIZE, &saved) == 0);
  const auto previous_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit tight = saved;
  tight.rlim_cur = static_cast<rlim_t>(size + 50);
  REQUIRE(setrlimit(RLIMIT_FSIZE, &tight) == 0);
  StoreError::Kind kind = StoreError::Kind::corrupt;
  try {
    writer->append(grid_keyframe(1, 8));
  } catch (const StoreError& e) {
    kind = e.kind;
  }
  setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, previous_handler);
  CHECK(kind == StoreError::Kind::io);
  CHECK(writer->count() == 1);
  CHECK(fs::file_size(file) == size);
  writer->append(grid_keyframe(2, 8));
  const LoadedRoute loaded = store.load("t");
  CHECK(loaded.route.keyframes.size() == 2);
  CHECK_FALSE(loaded.torn_tail.has_value());
}
