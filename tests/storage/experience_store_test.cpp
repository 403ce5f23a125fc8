// RouteStore experiences: kept, listed, loaded, deleted and pruned beside a route; a corrupt one
// is reported and skipped, never fatal for the route.

#include <signal.h>
#include <sys/resource.h>

#include <catch2/catch.hpp>

#include <algorithm>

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

Route three_keyframes() {
  Route r;
  r.name = "hall";
  r.camera = {856, 480};
  for (int i = 0; i < 3; ++i) r.keyframes.push_back(grid_keyframe(i, 3));
  return r;
}

// Keyframe 1 matched nothing: an empty scene holds its place.
Experience sample_experience() {
  Experience e;
  e.keyframes = {grid_keyframe(10, 2, false), Keyframe{}, grid_keyframe(12, 4, false)};
  return e;
}

Experience with_coco_names(Experience e) {
  for (Keyframe& k : e.keyframes) k = semvtr::test::with_coco_names(k);
  return e;
}

fs::path experience_file(const TempDir& dir, const std::string& e, const std::string& ext) {
  return dir.path() / "routes" / "hall" / "experiences" / (e + ext);
}

}  // namespace

TEST_CASE("a kept experience loads back with every keyframe, aligned by position", "[storage][experience]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("hall", three_keyframes(), nlohmann::json::object());
  const ExperienceInfo info = store.keep_experience("hall", sample_experience(), {{"world", "day-3"}});
  CHECK(info.keyframe_count == 3);
  CHECK(info.matched_keyframes == 2);
  const LoadedExperiences loaded = store.load_experiences("hall");
  REQUIRE(loaded.experiences.size() == 1);
  CHECK(loaded.problems.empty());
  Experience expected = with_coco_names(sample_experience());
  expected.id = info.id;
  CHECK(loaded.experiences[0] == expected);
  CHECK(loaded.info[0].conditions == nlohmann::json{{"world", "day-3"}});
}

TEST_CASE("experiences are listed oldest first with their date and conditions", "[storage][experience]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("hall", three_keyframes(), nlohmann::json::object());
  const std::string a = store.keep_experience("hall", sample_experience(), {{"day", 1}}).id;
  const std::string b = store.keep_experience("hall", sample_experience(), {{"day", 2}}).id;
  CHECK(a != b);
  const std::vector<ExperienceInfo> listed = store.experiences("hall");
  REQUIRE(listed.size() == 2);
  CHECK(listed[0].id == a);
  CHECK(listed[1].conditions == nlohmann::json{{"day", 2}});
  CHECK(listed[0].created_utc.size() == 24);  // "2026-12-22T15:03:12.123Z"
}

TEST_CASE("an experience with another number of keyframes than the route is refused", "[storage][experience]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("hall", three_keyframes(), nlohmann::json::object());
  Experience short_one;
  short_one.keyframes = {Keyframe{}, Keyframe{}};
  CHECK_THROWS_AS(store.keep_experience("hall", short_one), std::invalid_argument);
  CHECK(store.experiences("hall").empty());
}

TEST_CASE("a removed experience is neither listed nor loaded, and its files are gone", "[storage][experience]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("hall", three_keyframes(), nlohmann::json::object());
  const std::string e = store.keep_experience("hall", sample_experience()).id;
  store.remove_experience("hall", e);
  CHECK(store.experiences("hall").empty());
  CHECK(store.load_experiences("hall").experiences.empty());
  CHECK_FALSE(fs::exists(experience_file(dir, e, ".bin")));
  try {
    store.remove_experience("hall", e);
    FAIL("removed twice");
  } catch (const StoreError& x) {
    CHECK(x.kind == StoreError::Kind::not_found);
  }
}

TEST_CASE("a bit flipped in an experience's records skips that experience only", "[storage][experience]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("hall", three_keyframes(), nlohmann::json::object());
  const std::string bad = store.keep_experience("hall", sample_experience()).id;
  const std::string good = store.keep_experience("hall", sample_experience()).id;
  std::vector<std::uint8_t> bytes = read_bytes(experience_file(dir, bad, ".bin"));
  bytes[kKeyframeFileHeaderSize + kRecordHeaderSize + 3] ^= 0x10;  // inside the first payload
  write_bytes(experience_file(dir, bad, ".bin"), bytes);
  const LoadedExperiences loaded = store.load_experiences("hall");
  REQUIRE(loaded.experiences.size() == 1);
  CHECK(loaded.experiences[0].id == good);
  REQUIRE(loaded.problems.size() == 1);
  CHECK_THAT(loaded.problems[0], Catch::Contains(bad + ".bin") && Catch::Contains("experience skipped"));
  CHECK(store.load("hall").route.keyframes.size() == 3);  // the route itself is untouched
}

TEST_CASE("a torn experience file is reported and skipped", "[storage][experience]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("hall", three_keyframes(), nlohmann::json::object());
  const std::string e = store.keep_experience("hall", sample_experience()).id;
  std::vector<std::uint8_t> bytes = read_bytes(experience_file(dir, e, ".bin"));
  bytes.resize(bytes.size() - 5);
  write_bytes(experience_file(dir, e, ".bin"), bytes);
  const LoadedExperiences loaded = store.load_experiences("hall");
  CHECK(loaded.experiences.empty());
  REQUIRE(loaded.problems.size() == 1);
  CHECK_THAT(loaded.problems[0], Catch::Contains("truncated"));
}

TEST_CASE("an experience whose .json is not JSON is reported, the others load", "[storage][experience]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("hall", three_keyframes(), nlohmann::json::object());
  const std::string bad = store.keep_experience("hall", sample_experience()).id;
  store.keep_experience("hall", sample_experience());
  write_text(experience_file(dir, bad, ".json"), "{not json");
  std::vector<std::string> problems;
  CHECK(store.experiences("hall", &problems).size() == 1);
  REQUIRE(problems.size() == 1);
  CHECK_THAT(problems[0], Catch::Contains(bad + ".json"));
  const LoadedExperiences loaded = store.load_experiences("hall");
  CHECK(loaded.experiences.size() == 1);
  CHECK(loaded.problems.size() == 1);
}

TEST_CASE("an experience whose records file is missing is reported and skipped", "[storage][experience]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("hall", three_keyframes(), nlohmann::json::object());
  const std::string e = store.keep_experience("hall", sample_experience()).id;
  fs::remove(experience_file(dir, e, ".bin"));
  const LoadedExperiences loaded = store.load_experiences("hall");
  CHECK(loaded.experiences.empty());
  REQUIRE(loaded.problems.size() == 1);
  CHECK_THAT(loaded.problems[0], Catch::Contains(e + ".bin"));
}

TEST_CASE("use is counted per repeat: repeats + 1 for each loaded, wins added", "[storage][experience]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("hall", three_keyframes(), nlohmann::json::object());
  const std::string a = store.keep_experience("hall", sample_experience()).id;
  const std::string b = store.keep_experience("hall", sample_experience()).id;
  store.record_experience_use("hall", {a, b}, {{a, 7}});
  store.record_experience_use("hall", {a, b, "gone"}, {{a, 2}});
  const auto listed = store.experiences("hall");
  CHECK(listed[0].repeats == 2);
  CHECK(listed[0].wins == 9);
  CHECK(listed[1].repeats == 2);
  CHECK(listed[1].wins == 0);
}

TEST_CASE("pruning deletes an experience idle for max_idle_repeats repeats, not one that matched",
          "[storage][experience]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("hall", three_keyframes(), nlohmann::json::object());
  const std::string idle = store.keep_experience("hall", sample_experience()).id;
  const std::string used = store.keep_experience("hall", sample_experience()).id;
  for (int i = 0; i < 2; ++i) store.record_experience_use("hall", {idle, used}, {{used, 1}});
  CHECK(store.prune_experiences("hall", {.max_idle_repeats = 3, .max_count = 0}).empty());  // 2 < 3 repeats
  store.record_experience_use("hall", {idle, used}, {});
  CHECK(store.prune_experiences("hall", {.max_idle_repeats = 3, .max_count = 0}) == std::vector<std::string>{idle});
  REQUIRE(store.experiences("hall").size() == 1);
  CHECK(store.experiences("hall")[0].id == used);
}

TEST_CASE("pruning over max_count deletes the oldest", "[storage][experience]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("hall", three_keyframes(), nlohmann::json::object());
  std::vector<std::string> ids;
  for (int i = 0; i < 4; ++i) ids.push_back(store.keep_experience("hall", sample_experience()).id);
  CHECK(store.prune_experiences("hall", {.max_idle_repeats = 0, .max_count = 2}) ==
        std::vector<std::string>{ids[0], ids[1]});
  const auto listed = store.experiences("hall");
  REQUIRE(listed.size() == 2);
  CHECK(listed[0].id == ids[2]);
}

TEST_CASE("a route with no experiences lists none and removing the route removes them", "[storage][experience]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("hall", three_keyframes(), nlohmann::json::object());
  CHECK(store.experiences("hall").empty());
  CHECK(store.load_experiences("hall").problems.empty());
  store.keep_experience("hall", sample_experience());
  store.remove("hall");
  CHECK_FALSE(fs::exists(dir.path() / "routes" / "hall"));
}

namespace {

// While alive, no file of this process may grow past `bytes` (RLIMIT_FSIZE, SIGXFSZ ignored):
// a write beyond fails with EFBIG, as on a full disk.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved_);
    old_handler_ = signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{bytes, saved_.rlim_max};
    setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    signal(SIGXFSZ, old_handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;

 private:
  rlimit saved_{};
  void (*old_handler_)(int) = SIG_DFL;
};

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& entry : fs::directory_iterator(dir)) out.push_back(entry.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("a disk that fails while an experience is kept is a clear error that loses nothing, and the store goes on",
          "[storage][experience]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("hall", three_keyframes(), nlohmann::json::object());
  const std::string first = store.keep_experience("hall", sample_experience(), {{"lights", "on"}}).id;
  const fs::path experiences = experience_file(dir, first, "").parent_path();
  const std::vector<std::string> before = files_in(experiences);
  const std::vector<std::uint8_t> first_records = read_bytes(experience_file(dir, first, ".bin"));
  {
    const FileSizeLimit full(64);  // smaller than an experience's records: their write fails
    try {
      store.keep_experience("hall", sample_experience(), {{"lights", "off"}});
      FAIL("kept on a full disk");
    } catch (const StoreError& e) {
      CHECK(e.kind == StoreError::Kind::io);
      CHECK_THAT(e.what(), Catch::Contains("experiences") && Catch::Contains("File too large"));
    }
  }
  CHECK(files_in(experiences) == before);  // no half-written file, no temporary left
  CHECK(read_bytes(experience_file(dir, first, ".bin")) == first_records);
  const LoadedExperiences loaded = store.load_experiences("hall");
  CHECK(loaded.problems.empty());
  REQUIRE(loaded.experiences.size() == 1);
  CHECK(loaded.experiences[0].id == first);
  // Room again: the same call keeps the experience.
  const ExperienceInfo second = store.keep_experience("hall", sample_experience(), {{"lights", "off"}});
  CHECK(store.experiences("hall").size() == 2);
  CHECK(second.conditions["lights"] == "off");
}
