// RouteStore::recover: finishing interrupted teaches, sweeping leftovers, reporting damage.

#include <catch2/catch.hpp>

#include <algorithm>
#include <set>

#include "semvtr/storage/route_store.hpp"
#include "store_fixtures.hpp"

using namespace semvtr;
using semvtr::test::ended_pid;
using semvtr::test::grid_keyframe;
using semvtr::test::hidden;
using semvtr::test::read_bytes;
using semvtr::test::TempDir;
using semvtr::test::write_bytes;
using semvtr::test::write_text;
namespace fs = std::filesystem;

namespace {

const CameraSize kCamera{640, 480};

// A route whose teach ended without finish(), with `n` keyframes on disk.
void interrupted(RouteStore& store, const std::string& id, int n) {
  auto writer = store.create(id, "Interrupted " + id, kCamera, {{"profile", "paper"}});
  for (int i = 0; i < n; ++i) writer->append(grid_keyframe(i, 3));
}

std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

}  // namespace

TEST_CASE("recover finishes an interrupted teach with the keyframes on disk", "[storage][recover]") {
  TempDir dir;
  RouteStore store(dir.path());
  interrupted(store, "cut", 4);
  const RecoveryReport report = store.recover();
  REQUIRE(report.completed.size() == 1);
  CHECK(report.completed[0].id == "cut");
  const RouteManifest m = store.manifest("cut");
  CHECK(m.complete);
  CHECK(m.keyframe_count == 4);
  CHECK(m.name == "Interrupted cut");
  CHECK(m.config == nlohmann::json{{"profile", "paper"}});
  CHECK(store.load("cut").warnings.empty());
}

TEST_CASE("a recovered route says why and when in its metadata", "[storage][recover]") {
  TempDir dir;
  RouteStore store(dir.path());
  interrupted(store, "cut", 4);
  store.recover();
  const nlohmann::json recovered = store.manifest("cut").metadata.at("recovered");
  CHECK(recovered.at("reason") ==
        "the teach was interrupted (the process ended before the route was finished); "
        "4 keyframes recovered from keyframes.bin");
  const std::string at = recovered.at("at");
  REQUIRE(at.size() == 24);
  CHECK(at[10] == 'T');
  CHECK(at.back() == 'Z');
}

TEST_CASE("recover counts only whole records and says the last one was torn", "[storage][recover]") {
  TempDir dir;
  RouteStore store(dir.path());
  interrupted(store, "cut", 3);
  const fs::path file = dir.path() / "routes/cut/keyframes.bin";
  std::vector<std::uint8_t> bytes = read_bytes(file);
  const std::vector<std::uint8_t> record = encode_record(grid_keyframe(3, 3));
  bytes.insert(bytes.end(), record.begin(), record.begin() + 20);  // killed mid-write
  write_bytes(file, bytes);
  const RecoveryReport report = store.recover();
  REQUIRE(report.completed.size() == 1);
  CHECK(report.completed[0].keyframe_count == 3);
  CHECK_THAT(report.completed[0].metadata["recovered"]["reason"].get<std::string>(),
             Catch::Contains("3 keyframes recovered") && Catch::Contains("the record being written was incomplete"));
  CHECK(report.damaged.empty());
}

TEST_CASE("recover finishes a teach interrupted before its first keyframe as empty", "[storage][recover]") {
  TempDir dir;
  RouteStore store(dir.path());
  interrupted(store, "empty", 0);
  REQUIRE(store.recover().completed.size() == 1);
  CHECK(store.manifest("empty").complete);
  CHECK(store.manifest("empty").keyframe_count == 0);
}

TEST_CASE("recover leaves a route that a live writer is teaching alone", "[storage][recover]") {
  TempDir dir;
  RouteStore store(dir.path());
  auto writer = store.create("live", "live", kCamera, nlohmann::json::object());
  writer->append(grid_keyframe(0, 3));
  CHECK(RouteStore(dir.path()).recover().completed.empty());
  CHECK_FALSE(store.manifest("live").complete);
  writer->append(grid_keyframe(1, 3));
  CHECK(writer->finish().keyframe_count == 2);
  CHECK_FALSE(store.manifest("live").metadata.contains("recovered"));
}

TEST_CASE("recover leaves finished routes as they are", "[storage][recover]") {
  TempDir dir;
  RouteStore store(dir.path());
  Route route;
  route.keyframes = {grid_keyframe(0, 2), grid_keyframe(1, 2)};
  store.save("done", route, nlohmann::json::object(), {{"pilot", "manual"}});
  const std::vector<std::uint8_t> before = read_bytes(dir.path() / "routes/done/manifest.json");
  const RecoveryReport report = store.recover();
  CHECK(report.completed.empty());
  CHECK(report.swept.empty());
  CHECK(report.damaged.empty());
  CHECK(read_bytes(dir.path() / "routes/done/manifest.json") == before);
}

TEST_CASE("recover sweeps the staging and trash folders and temp files of ended processes", "[storage][recover]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("r", Route{}, nlohmann::json::object());
  const fs::path routes = dir.path() / "routes";
  const long dead = ended_pid();
  fs::create_directories(routes / hidden("staging", dead) / "thumbs");
  fs::create_directory(routes / hidden("trash-r-2", dead));
  write_text(routes / hidden("trash-r-2", dead) / "keyframes.bin", "half deleted");
  write_text(routes / "r" / hidden("manifest.json", dead), "{");
  fs::create_directory(routes / "r/thumbs");
  write_text(routes / "r/thumbs" / hidden("3.jpg", dead), "\xFF\xD8");
  const RecoveryReport report = store.recover();
  const std::set<fs::path> swept(report.swept.begin(), report.swept.end());
  CHECK(swept == std::set<fs::path>{routes / hidden("staging", dead), routes / hidden("trash-r-2", dead),
                                    routes / "r" / hidden("manifest.json", dead),
                                    routes / "r/thumbs" / hidden("3.jpg", dead)});
  CHECK(names_in(routes) == std::set<std::string>{"r"});
  CHECK(names_in(routes / "r") == std::set<std::string>{"manifest.json", "keyframes.bin", "thumbs"});
  CHECK(names_in(routes / "r/thumbs").empty());
}

TEST_CASE("recover keeps the leftovers of running processes and foreign hidden files", "[storage][recover]") {
  TempDir dir;
  RouteStore store(dir.path());
  const fs::path routes = dir.path() / "routes";
  const std::set<std::string> kept = {hidden("staging", ::getppid()), ".keep", ".staging-12-not-hex-digits!"};
  for (const std::string& name : kept) fs::create_directory(routes / name);
  CHECK(store.recover().swept.empty());
  CHECK(names_in(routes) == kept);
}

TEST_CASE("recover reports damaged routes and leaves them", "[storage][recover]") {
  TempDir dir;
  RouteStore store(dir.path());
  Route route;
  route.keyframes = {grid_keyframe(0, 2), grid_keyframe(1, 2), grid_keyframe(2, 2)};
  store.save("flipped", route, nlohmann::json::object());
  const fs::path file = dir.path() / "routes/flipped/keyframes.bin";
  std::vector<std::uint8_t> bytes = read_bytes(file);
  bytes[kKeyframeFileHeaderSize + encode_record(route.keyframes[0]).size() + kRecordHeaderSize + 2] ^= 0x10;
  write_bytes(file, bytes);
  store.save("broken", route, nlohmann::json::object());
  write_text(dir.path() / "routes/broken/manifest.json", "{ not json");
  interrupted(store, "headless", 1);
  write_text(dir.path() / "routes/headless/keyframes.bin", "PK\x03\x04 not keyframes");

  RecoveryReport report = store.recover();
  CHECK(report.completed.empty());
  std::sort(report.damaged.begin(), report.damaged.end());
  REQUIRE(report.damaged.size() == 3);
  CHECK_THAT(report.damaged[0], Catch::Contains("routes/broken/manifest.json") && Catch::Contains("not valid JSON"));
  CHECK_THAT(report.damaged[1],
             Catch::Contains("routes/flipped/keyframes.bin: record 1") && Catch::Contains("resynchronised"));
  CHECK_THAT(report.damaged[2],
             Catch::Contains("routes/headless/keyframes.bin") && Catch::Contains("not a semvtr keyframe file"));
  CHECK_FALSE(store.manifest("headless").complete);
  CHECK(read_bytes(file) == bytes);
}

TEST_CASE("the recovery report reads as one line per route finished, folder swept and problem", "[storage][recover]") {
  RecoveryReport report;
  RouteManifest m;
  m.id = "lab";
  m.metadata = {{"recovered", {{"reason", "the teach was interrupted"}, {"at", "2026-12-12T15:02:52.123Z"}}}};
  report.completed.push_back(m);
  report.swept.push_back("DATA/routes/.staging-12-0123456789abcdef");
  report.damaged.push_back("DATA/routes/x/manifest.json: not valid JSON");
  CHECK(report.lines() ==
        std::vector<std::string>{"recovered route lab: the teach was interrupted",
                                 "swept DATA/routes/.staging-12-0123456789abcdef (left by an interrupted write or "
                                 "removal)",
                                 "damaged: DATA/routes/x/manifest.json: not valid JSON"});
}
