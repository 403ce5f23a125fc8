// RouteStore: round trips, the size bound, ids, manifests, list/rename/remove, thumbnails.

#include <catch2/catch.hpp>

#include <algorithm>
#include <functional>
#include <set>
#include <tuple>

#include "semvtr/storage/route_store.hpp"
#include "store_fixtures.hpp"

using namespace semvtr;
using semvtr::test::grid_keyframe;
using semvtr::test::read_bytes;
using semvtr::test::TempDir;
using semvtr::test::with_coco_names;
using semvtr::test::write_text;
namespace fs = std::filesystem;

namespace {

const CameraSize kCamera{856, 480};

Route sample_route(int n, int objects = 4) {
  Route r;
  r.name = "Lab loop";
  r.camera = kCamera;
  for (int i = 0; i < n; ++i) r.keyframes.push_back(grid_keyframe(i, objects, i % 2 == 0));
  return r;
}

Route with_coco_names(Route r) {
  for (Keyframe& k : r.keyframes) k = semvtr::test::with_coco_names(k);
  return r;
}

StoreError::Kind error_kind(const std::function<void()>& f) {
  try {
    f();
  } catch (const StoreError& e) {
    return e.kind;
  }
  FAIL("no StoreError thrown");
  return StoreError::Kind::io;
}

std::string error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const StoreError& e) {
    return e.what();
  }
  FAIL("no StoreError thrown");
  return {};
}

}  // namespace

TEST_CASE("a taught route loads back with every keyframe", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  const Route taught = sample_route(5);
  auto writer = store.create("lab", "Lab loop", kCamera, {{"profile", "paper"}});
  for (const Keyframe& k : taught.keyframes) writer->append(k);
  CHECK(writer->count() == 5);
  const RouteManifest done = writer->finish({{"world", "sfu-arena"}});
  CHECK(done.complete);
  CHECK(done.keyframe_count == 5);

  const LoadedRoute loaded = store.load("lab");
  CHECK(loaded.route == with_coco_names(taught));
  CHECK_FALSE(loaded.torn_tail.has_value());
  CHECK(loaded.torn_offset == -1);
  CHECK(loaded.warnings.empty());
  CHECK(loaded.manifest.config == nlohmann::json{{"profile", "paper"}});
  CHECK(loaded.manifest.metadata == nlohmann::json{{"world", "sfu-arena"}});
  CHECK(loaded.manifest.camera == kCamera);
}

TEST_CASE("a saved route loads back with its manifest", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  const RouteManifest saved = store.save("offline", sample_route(7), {{"a", 1}}, {{"length_m", 12.5}});
  const LoadedRoute loaded = store.load("offline");
  CHECK(loaded.route == with_coco_names(sample_route(7)));
  CHECK(loaded.manifest.id == "offline");
  CHECK(loaded.manifest.name == "Lab loop");
  CHECK(loaded.manifest.keyframe_count == 7);
  CHECK(loaded.manifest.complete);
  CHECK(loaded.manifest.created_utc == saved.created_utc);
  CHECK(loaded.manifest.metadata["length_m"] == 12.5);
  CHECK(store.manifest("offline").keyframe_count == 7);
}

TEST_CASE("the manifest on disk carries the documented keys", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  auto writer = store.create("m", "Lab loop", kCamera, {{"profile", "paper"}});
  writer->append(grid_keyframe(0, 1));
  const RouteManifest done = writer->finish({{"world", "arena"}});
  const nlohmann::json j = nlohmann::json::parse(read_bytes(dir.path() / "routes/m/manifest.json"));
  const nlohmann::json expected = {{"format", "semvtr-route"},
                                   {"format_version", 1},
                                   {"id", "m"},
                                   {"name", "Lab loop"},
                                   {"created_utc", done.created_utc},
                                   {"keyframe_count", 1},
                                   {"complete", true},
                                   {"camera", {{"width_px", 856}, {"height_px", 480}}},
                                   {"config", {{"profile", "paper"}}},
                                   {"metadata", {{"world", "arena"}}}};
  CHECK(j == expected);
  // ISO 8601 UTC with milliseconds, e.g. 2026-12-12T15:02:52.123Z
  REQUIRE(done.created_utc.size() == 24);
  CHECK(done.created_utc[10] == 'T');
  CHECK(done.created_utc[19] == '.');
  CHECK(done.created_utc.back() == 'Z');
}

TEST_CASE("a keyframe of 8 objects takes at most 160 bytes on disk", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  auto writer = store.create("big", "big", kCamera, nlohmann::json::object());
  const fs::path file = dir.path() / "routes/big/keyframes.bin";
  const auto header_size = fs::file_size(file);
  CHECK(header_size == kKeyframeFileHeaderSize);
  for (int i = 0; i < 100; ++i) writer->append(grid_keyframe(i, 8, true));
  const auto per_keyframe = (fs::file_size(file) - header_size) / 100.0;
  CHECK(per_keyframe <= 160.0);
  CHECK(per_keyframe == 131.0);
}

TEST_CASE("each append is on disk before append returns", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  auto writer = store.create("live", "live", kCamera, nlohmann::json::object());
  writer->append(grid_keyframe(0, 3));
  writer->append(grid_keyframe(1, 3));
  // Another store instance (as after a crash) sees both records while the writer is open.
  const LoadedRoute seen = RouteStore(dir.path()).load("live");
  CHECK(seen.route.keyframes.size() == 2);
}

TEST_CASE("an interrupted teach leaves a loadable route", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  {
    auto writer = store.create("cut", "Cut short", kCamera, nlohmann::json::object());
    for (int i = 0; i < 4; ++i) writer->append(grid_keyframe(i, 2));
  }  // destroyed without finish()
  const LoadedRoute loaded = store.load("cut");
  CHECK(loaded.route.keyframes.size() == 4);
  CHECK(loaded.manifest.keyframe_count == 4);
  CHECK_FALSE(loaded.manifest.complete);
  CHECK_FALSE(loaded.torn_tail.has_value());
  REQUIRE(loaded.warnings.size() == 1);
  CHECK_THAT(loaded.warnings[0], Catch::Contains("never finished"));
  CHECK(store.list().size() == 1);
}

TEST_CASE("a keyframe count mismatch is reported and the records are trusted", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("r", sample_route(3), nlohmann::json::object());
  const fs::path manifest = dir.path() / "routes/r/manifest.json";
  nlohmann::json j = nlohmann::json::parse(read_bytes(manifest));
  j["keyframe_count"] = 10;
  write_text(manifest, j.dump());
  const LoadedRoute loaded = store.load("r");
  CHECK(loaded.route.keyframes.size() == 3);
  CHECK(loaded.manifest.keyframe_count == 3);
  REQUIRE(loaded.warnings.size() == 1);
  CHECK_THAT(loaded.warnings[0], Catch::Contains("10") && Catch::Contains("3"));
}

TEST_CASE("route ids follow the rules", "[storage][id]") {
  CHECK(is_valid_route_id("lab-loop_2.v1"));
  CHECK(is_valid_route_id("a.b-"));
  CHECK(is_valid_route_id(std::string(64, 'a')));
  const std::vector<std::string> bad_ids = {"",
                                            "..",
                                            ".",
                                            ".hidden",
                                            "a/b",
                                            "/abs",
                                            "a\\b",
                                            "sp ace",
                                            "caf\xc3\xa9",
                                            std::string(65, 'a'),
                                            std::string("nul\0x", 5),
                                            "a..b",
                                            "x.."};
  for (const std::string& bad : bad_ids) CHECK_FALSE(is_valid_route_id(bad));
}

TEST_CASE("every operation refuses a bad id with bad_id", "[storage][id]") {
  TempDir dir;
  RouteStore store(dir.path());
  const auto bad_ids = {std::string(".."),    std::string("a/b"),     std::string(""),
                        std::string(65, 'x'), std::string(".hidden"), std::string("../../etc")};
  for (const std::string& id : bad_ids) {
    INFO("id: " << id);
    CHECK(error_kind([&] { store.create(id, "n", kCamera, nlohmann::json::object()); }) == StoreError::Kind::bad_id);
    CHECK(error_kind([&] { store.save(id, sample_route(1), nlohmann::json::object()); }) == StoreError::Kind::bad_id);
    CHECK(error_kind([&] { store.load(id); }) == StoreError::Kind::bad_id);
    CHECK(error_kind([&] { store.manifest(id); }) == StoreError::Kind::bad_id);
    CHECK(error_kind([&] { store.exists(id); }) == StoreError::Kind::bad_id);
    CHECK(error_kind([&] { store.rename(id, "x"); }) == StoreError::Kind::bad_id);
    CHECK(error_kind([&] { store.remove(id); }) == StoreError::Kind::bad_id);
    CHECK(error_kind([&] { store.thumbnail(id, 0); }) == StoreError::Kind::bad_id);
  }
  // Nothing was created anywhere, inside or outside the data directory.
  CHECK(fs::is_empty(dir.path() / "routes"));
  CHECK(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()) == 1);
}

TEST_CASE("a bad id error says what is wrong with it", "[storage][id]") {
  TempDir dir;
  RouteStore store(dir.path());
  CHECK_THAT(error_message([&] { store.load("a/b"); }), Catch::Contains("a/b") && Catch::Contains("slash"));
  CHECK_THAT(error_message([&] { store.load(""); }), Catch::Contains("empty"));
  CHECK_THAT(error_message([&] { store.load(std::string(65, 'x')); }), Catch::Contains("64"));
  CHECK_THAT(error_message([&] { store.load(".hidden"); }), Catch::Contains("'.'"));
  CHECK_THAT(error_message([&] { store.load("a..b"); }), Catch::Contains("\"..\""));
}

TEST_CASE("a missing route is not_found and a taken id is already_exists", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  CHECK_FALSE(store.exists("nope"));
  CHECK(error_kind([&] { store.load("nope"); }) == StoreError::Kind::not_found);
  CHECK(error_kind([&] { store.rename("nope", "x"); }) == StoreError::Kind::not_found);
  CHECK(error_kind([&] { store.remove("nope"); }) == StoreError::Kind::not_found);
  CHECK(error_kind([&] { store.thumbnail("nope", 0); }) == StoreError::Kind::not_found);
  store.save("taken", sample_route(1), nlohmann::json::object());
  CHECK(error_kind([&] { store.create("taken", "n", kCamera, nlohmann::json::object()); }) ==
        StoreError::Kind::already_exists);
  CHECK(error_kind([&] { store.save("taken", sample_route(2), nlohmann::json::object()); }) ==
        StoreError::Kind::already_exists);
  CHECK(store.load("taken").route.keyframes.size() == 1);
}

TEST_CASE("creating and saving leave no temporary files behind", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("a", sample_route(2), nlohmann::json::object());
  store.create("b", "b", kCamera, nlohmann::json::object())->finish();
  store.rename("a", "renamed");
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir.path() / "routes"))
    names.insert(fs::relative(e.path(), dir.path() / "routes").string());
  CHECK(names ==
        std::set<std::string>{"a", "a/manifest.json", "a/keyframes.bin", "b", "b/manifest.json", "b/keyframes.bin"});
}

TEST_CASE("list returns every route sorted by creation time", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  for (const char* id : {"zeta", "alpha", "mid"}) store.save(id, sample_route(1), nlohmann::json::object());
  const std::vector<RouteManifest> all = store.list();
  REQUIRE(all.size() == 3);
  for (std::size_t i = 1; i < all.size(); ++i)
    CHECK(std::tie(all[i - 1].created_utc, all[i - 1].id) < std::tie(all[i].created_utc, all[i].id));
  std::set<std::string> ids;
  for (const RouteManifest& m : all) ids.insert(m.id);
  CHECK(ids == std::set<std::string>{"zeta", "alpha", "mid"});
}

TEST_CASE("list skips and reports corrupt entries", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("good", sample_route(1), nlohmann::json::object());
  store.save("broken", sample_route(1), nlohmann::json::object());
  write_text(dir.path() / "routes/broken/manifest.json", "{ not json");
  fs::create_directory(dir.path() / "routes/empty");
  write_text(dir.path() / "routes/stray.txt", "hello");
  fs::create_directory(dir.path() / "routes/bad name");
  std::vector<std::string> problems;
  const std::vector<RouteManifest> all = store.list(&problems);
  REQUIRE(all.size() == 1);
  CHECK(all[0].id == "good");
  REQUIRE(problems.size() == 4);
  std::sort(problems.begin(), problems.end());
  CHECK_THAT(problems[0], Catch::Contains("routes/bad name") && Catch::Contains("not a valid route id"));
  CHECK_THAT(problems[1], Catch::Contains("routes/broken/manifest.json") && Catch::Contains("not valid JSON"));
  CHECK_THAT(problems[2], Catch::Contains("routes/empty/manifest.json") && Catch::Contains("missing"));
  CHECK_THAT(problems[3], Catch::Contains("routes/stray.txt") && Catch::Contains("not a route folder"));
  CHECK(store.list().size() == 1);  // without a problem list too
}

TEST_CASE("rename changes the display name only", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("r", sample_route(3), nlohmann::json::object());
  const RouteManifest renamed = store.rename("r", "Kitchen, second try");
  CHECK(renamed.name == "Kitchen, second try");
  CHECK(renamed.id == "r");
  const LoadedRoute loaded = store.load("r");
  CHECK(loaded.manifest.name == "Kitchen, second try");
  CHECK(loaded.route.name == "Kitchen, second try");
  CHECK(loaded.route.keyframes.size() == 3);
}

TEST_CASE("a rename during teaching survives finish", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  auto writer = store.create("t", "before", kCamera, nlohmann::json::object());
  writer->append(grid_keyframe(0, 1));
  store.rename("t", "after");
  CHECK(writer->finish().name == "after");
  CHECK(store.manifest("t").name == "after");
}

TEST_CASE("remove deletes the route and all its files", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  store.save("gone", sample_route(2), nlohmann::json::object());
  store.save("kept", sample_route(2), nlohmann::json::object());
  store.remove("gone");
  CHECK_FALSE(store.exists("gone"));
  CHECK(error_kind([&] { store.load("gone"); }) == StoreError::Kind::not_found);
  REQUIRE(store.list().size() == 1);
  CHECK(store.list()[0].id == "kept");
  CHECK(std::distance(fs::directory_iterator(dir.path() / "routes"), fs::directory_iterator()) == 1);
}

TEST_CASE("finishing a route removed while teaching is not_found", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  auto writer = store.create("t", "t", kCamera, nlohmann::json::object());
  writer->append(grid_keyframe(0, 1));
  store.remove("t");
  CHECK(error_kind([&] { writer->finish(); }) == StoreError::Kind::not_found);
  CHECK_FALSE(store.exists("t"));
}

TEST_CASE("thumbnails are stored per keyframe and read back", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  const std::vector<std::uint8_t> jpeg0 = {0xFF, 0xD8, 0xFF, 0xE0, 1, 2, 3, 0xFF, 0xD9};
  const std::vector<std::uint8_t> jpeg2 = {0xFF, 0xD8, 0xFF, 0xDB, 9, 0xFF, 0xD9};
  auto writer = store.create("t", "t", kCamera, nlohmann::json::object());
  writer->append(grid_keyframe(0, 1), jpeg0);
  writer->append(grid_keyframe(1, 1));
  writer->append(grid_keyframe(2, 1), jpeg2);
  writer->finish();
  CHECK(store.thumbnail("t", 0) == jpeg0);
  CHECK_FALSE(store.thumbnail("t", 1).has_value());
  CHECK(store.thumbnail("t", 2) == jpeg2);
  CHECK_FALSE(store.thumbnail("t", 3).has_value());
  CHECK_FALSE(store.thumbnail("t", -1).has_value());
}

TEST_CASE("a thumbnail that is not a JPEG is refused and nothing is appended", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  auto writer = store.create("t", "t", kCamera, nlohmann::json::object());
  CHECK_THROWS_AS(writer->append(grid_keyframe(0, 1), {0x89, 'P', 'N', 'G'}), std::invalid_argument);
  CHECK(writer->count() == 0);
  CHECK(store.load("t").route.keyframes.empty());
}

TEST_CASE("a keyframe that cannot be stored is refused and nothing is written", "[storage]") {
  TempDir dir;
  RouteStore store(dir.path());
  auto writer = store.create("t", "t", kCamera, nlohmann::json::object());
  Keyframe bad = grid_keyframe(0, 1);
  bad.scene.objects[0].class_id = -1;
  CHECK_THROWS_AS(writer->append(bad, {0xFF, 0xD8}), std::invalid_argument);
  writer->append(grid_keyframe(1, 1));
  CHECK(writer->count() == 1);
  CHECK(store.load("t").route.keyframes.size() == 1);
  CHECK_FALSE(store.thumbnail("t", 0).has_value());
}

TEST_CASE("make_id derives a fresh id from the display name", "[storage][id]") {
  TempDir dir;
  RouteStore store(dir.path());
  CHECK(store.make_id("Lab loop 2") == "lab-loop-2");
  CHECK(store.make_id("  Küche / Flur!! ") == "k-che-flur");
  CHECK(store.make_id("") == "route");
  CHECK(store.make_id("../..") == "route");
  store.save("lab-loop-2", sample_route(1), nlohmann::json::object());
  CHECK(store.make_id("Lab loop 2") == "lab-loop-2-2");
  store.save("lab-loop-2-2", sample_route(1), nlohmann::json::object());
  CHECK(store.make_id("Lab loop 2") == "lab-loop-2-3");
}

TEST_CASE("make_id keeps long names within the id length and unique", "[storage][id]") {
  TempDir dir;
  RouteStore store(dir.path());
  const std::string name(100, 'a');
  std::set<std::string> ids;
  for (int i = 0; i < 12; ++i) {
    const std::string id = store.make_id(name);
    CHECK(is_valid_route_id(id));
    CHECK(id.size() <= kMaxRouteIdLength);
    ids.insert(id);
    store.create(id, name, kCamera, nlohmann::json::object())->finish();
  }
  CHECK(ids.size() == 12);
  CHECK(ids.count(std::string(64, 'a')) == 1);
  CHECK(ids.count(std::string(61, 'a') + "-12") == 1);
}

TEST_CASE("the store refuses a data directory it cannot use", "[storage]") {
  TempDir dir;
  write_text(dir.path() / "file", "x");
  try {
    RouteStore store(dir.path() / "file");
    FAIL("constructed over a file");
  } catch (const StoreError& e) {
    CHECK(e.kind == StoreError::Kind::io);
    CHECK_THAT(e.what(), Catch::Contains("routes"));
  }
}
