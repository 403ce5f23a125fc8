// The flight recorder and store: records read back bit for bit, a torn or damaged record loses
// only itself, a failing disk stops the recording and not the caller, the size budget prunes
// the oldest flights.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <tuple>

#include "semvtr/storage/flight_store.hpp"
#include "semvtr/storage/keyframe_codec.hpp"
#include "store_fixtures.hpp"

namespace semvtr {
namespace {

using test::TempDir;

Detection detection(int class_id, float x, std::string name = {}) {
  Detection d;
  d.class_id = class_id;
  d.class_name = name.empty() ? "person" : name;
  d.box = {x, 20.125f, x + 33.3f, 91.7f};
  d.confidence = 0.61803f;
  return d;
}

Mission::Step repeat_step(int keyframe, std::string event) {
  Mission::Step s;
  s.state = MissionState::repeating;
  s.command = {0.1 / 3, -0.2, 0.0, 1e-17};
  RepeatStep r;
  r.state = MissionState::repeating;
  r.command = s.command;
  r.observation = true;
  r.localized = true;
  r.keyframe = KeyframeIndex{keyframe};
  r.match = MatchResult{
      true, KeyframeIndex{keyframe}, 0.97, 0.5, 0.25, std::numeric_limits<double>::infinity(), true, false, 7};
  r.event = std::move(event);
  r.control.theta_funnel = 0.01;
  r.control.explanation = {{0, keyframe, 1, 0.125, -0.5, 0.75}};
  s.repeat = r;
  return s;
}

FlightHeader repeat_header() {
  FlightHeader h;
  h.kind = FlightKind::repeat;
  h.route_id = "lab";
  h.route_name = "Lab loop";
  h.config = {{"profile", "default"}};
  h.camera = {640, 480};
  h.started_utc = "2026-12-22T11:55:00.000Z";
  h.software_version = "test";
  return h;
}

// A sink into memory that fails from its `fail_at`-th append on (0: never).
struct MemorySink : FlightSink {
  std::vector<std::uint8_t>* bytes;
  int fail_at = 0, appends = 0;
  explicit MemorySink(std::vector<std::uint8_t>* out, int fail = 0) : bytes(out), fail_at(fail) {}
  void append(const std::vector<std::uint8_t>& b) override {
    if (fail_at > 0 && ++appends >= fail_at)
      throw StoreError(StoreError::Kind::io, "flight.bin: write: No space left on device");
    bytes->insert(bytes->end(), b.begin(), b.end());
  }
  void sync() override {}
};

VehicleState full_vehicle() { return {Pose{1.0 / 3, 2, 3, -0.5}, 0.25, 1.2, WorldVelocity{0.3, -0.1}}; }

// A repeat flight of three ticks (localized at tick 1, lost at tick 2) and an end; `before_end`
// (optional) receives the size before the end record.
std::vector<std::uint8_t> three_tick_flight(const Route& route, std::size_t* before_end = nullptr) {
  std::vector<std::uint8_t> bytes;
  FlightRecorder recorder(std::make_unique<MemorySink>(&bytes), repeat_header(), &route);
  recorder.tick(0.5, {detection(0, 10.1f)}, full_vehicle(), repeat_step(0, ""));
  recorder.tick(0.6, {detection(0, 11.1f), detection(200, 5, "drone")}, full_vehicle(), repeat_step(1, "localized"));
  recorder.tick(0.7, {}, {}, repeat_step(2, "lost"));
  if (before_end) *before_end = bytes.size();
  recorder.finish("finished", "reached the end");
  return bytes;
}

Route two_keyframe_route() {
  Route route;
  route.name = "Lab loop";
  route.camera = {640, 480};
  route.keyframes = {test::grid_keyframe(1, 3), test::grid_keyframe(2, 2, false)};
  route.keyframes[0].scene.objects[0].box.x1 = 1.0f / 3;  // off the keyframe file's grid
  route.keyframes[1].odometer_m = 0.1 + 0.2;              // the matcher's prior reads it
  for (Keyframe& k : route.keyframes) k = test::with_coco_names(k);
  return route;
}

// Records one repeat into `store` (of `route` when given) by `fly`, finished or not as `fly`
// leaves it; returns its id.
template <class Fly> std::string recorded(const FlightStore& store, const Route* route, Fly fly) {
  const std::unique_ptr<FlightRecorder> recorder = store.start(repeat_header(), route);
  fly(*recorder);
  return recorder->id();
}

std::vector<FlightTick> all_ticks(FlightReader& reader) {
  std::vector<FlightTick> out;
  while (auto t = reader.next_tick()) out.push_back(std::move(*t));
  return out;
}

}  // namespace

TEST_CASE("a flight reads back bit for bit: header, route, inputs and decisions") {
  TempDir dir;
  const Route route = two_keyframe_route();
  test::write_bytes(dir.path() / "f.flight", three_tick_flight(route));
  FlightReader reader(dir.path() / "f.flight");
  CHECK(reader.header().route_id == "lab");
  CHECK(reader.header().camera == CameraSize{640, 480});
  CHECK(reader.route().keyframes == route.keyframes);
  const auto ticks = all_ticks(reader);
  REQUIRE(ticks.size() == 3);
  CHECK(ticks[1].index == 1);
  CHECK(ticks[1].t_s == 0.6);
  CHECK(ticks[1].detections == std::vector<Detection>{detection(0, 11.1f), detection(200, 5, "drone")});
  CHECK(ticks[0].vehicle.T_world_body == Pose{1.0 / 3, 2, 3, -0.5});
  CHECK(ticks[0].vehicle.v_world->y == -0.1);
  CHECK_FALSE(ticks[2].vehicle.heading_rad.has_value());
  CHECK(decision_fields(ticks[1].step) == decision_fields(repeat_step(1, "localized")));
  CHECK(ticks[1].step.repeat->match->margin == std::numeric_limits<double>::infinity());
  REQUIRE(reader.end().has_value());
  CHECK(reader.end()->outcome == "finished");
  CHECK(reader.problems().empty());
}

TEST_CASE("a teach tick of two COCO detections and a heading takes 118 bytes") {
  // 8 record header + 1 type + 4 index + 8 t + 2 count + 2 x (4 class + 5 x 4 floats + 2 name)
  // + 1 vehicle flags + 8 heading + 1 state + 32 command + 1 flags = 118
  std::vector<std::uint8_t> bytes;
  FlightHeader header = repeat_header();
  header.kind = FlightKind::teach;
  FlightRecorder recorder(std::make_unique<MemorySink>(&bytes), header, nullptr);
  const std::uint64_t before = recorder.bytes();
  Mission::Step step;
  step.state = MissionState::teaching;
  recorder.tick(1.0, {detection(0, 1), detection(2, 3, "car")}, {std::nullopt, 0.5, std::nullopt, std::nullopt}, step);
  CHECK(recorder.bytes() - before == 118);
  CHECK(bytes.size() == recorder.bytes());
}

TEST_CASE("a flight torn anywhere inside its last record keeps every record before it") {
  TempDir dir;
  std::size_t before_end = 0;
  const std::vector<std::uint8_t> whole = three_tick_flight(two_keyframe_route(), &before_end);
  REQUIRE(whole.size() - before_end > 8);
  for (std::size_t cut = before_end + 1; cut < whole.size(); ++cut) {
    test::write_bytes(dir.path() / "f.flight",
                      std::vector<std::uint8_t>(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(cut)));
    FlightReader reader(dir.path() / "f.flight");
    CHECK(all_ticks(reader).size() == 3);
    CHECK_FALSE(reader.end().has_value());
    REQUIRE(reader.problems().size() == 1);
    CHECK_THAT(reader.problems()[0], Catch::Contains("truncated") && Catch::Contains("the flight ends there"));
  }
}

TEST_CASE("a tick record that fails its CRC is skipped and the ticks after it are kept") {
  TempDir dir;
  std::vector<std::uint8_t> bytes = three_tick_flight(two_keyframe_route());
  // Flip a byte in the middle tick: find it by its t_s (0.6) bytes.
  const double t = 0.6;
  std::uint8_t pattern[8];
  std::memcpy(pattern, &t, 8);
  const auto at = std::search(bytes.begin(), bytes.end(), pattern, pattern + 8);
  REQUIRE(at != bytes.end());
  *(at + 20) ^= 0x40;
  test::write_bytes(dir.path() / "f.flight", bytes);
  FlightReader reader(dir.path() / "f.flight");
  const auto ticks = all_ticks(reader);
  REQUIRE(ticks.size() == 2);
  CHECK(ticks[0].index == 0);
  CHECK(ticks[1].index == 2);
  CHECK(reader.end().has_value());
  REQUIRE(reader.problems().size() == 1);
  CHECK_THAT(reader.problems()[0], Catch::Contains("fails its CRC check"));
}

TEST_CASE("a file that is not a flight is refused with the reason") {
  TempDir dir;
  test::write_text(dir.path() / "f.flight", "{\"not\": \"a flight\"}");
  CHECK_THROWS_WITH(FlightReader(dir.path() / "f.flight"), Catch::Contains("not a semvtr flight file"));
  test::write_bytes(dir.path() / "g.flight", {});
  CHECK_THROWS_AS(FlightReader(dir.path() / "g.flight"), StoreError);
  std::vector<std::uint8_t> bytes = three_tick_flight(two_keyframe_route());
  bytes[16 + 8 + 3] ^= 0xFF;  // inside the header record's payload
  test::write_bytes(dir.path() / "h.flight", bytes);
  CHECK_THROWS_WITH(FlightReader(dir.path() / "h.flight"), Catch::Contains("no whole header record"));
  CHECK_THROWS_AS(FlightReader(dir.path() / "missing.flight"), StoreError);
}

TEST_CASE("a failing disk stops the recording, is reported once, and never throws") {
  std::vector<std::uint8_t> bytes;
  FlightRecorder recorder(std::make_unique<MemorySink>(&bytes, 4), repeat_header(), nullptr);  // 3 appends pass
  for (int i = 0; i < 5; ++i) recorder.tick(0.1 * i, {detection(0, 1)}, {}, repeat_step(i, ""));
  CHECK(recorder.ticks() == 2);  // header, tick 0, tick 1; tick 2 failed
  CHECK_FALSE(recorder.recording());
  const auto error = recorder.take_error();
  REQUIRE(error.has_value());
  CHECK_THAT(*error, Catch::Contains("No space left on device"));
  CHECK_FALSE(recorder.take_error().has_value());
  recorder.image(1.0, {0xFF, 0xD8});
  recorder.finish("finished", "");
  CHECK(recorder.bytes() == bytes.size());
}

TEST_CASE("images are due at image_hz of flight time") {
  std::vector<std::uint8_t> bytes;
  FlightRecorderConfig config;
  config.image_hz = 2;
  FlightRecorder recorder(std::make_unique<MemorySink>(&bytes), repeat_header(), nullptr, config);
  CHECK(recorder.wants_image(10.0));
  recorder.image(10.0, {0xFF, 0xD8, 0x00});
  CHECK_FALSE(recorder.wants_image(10.49));
  CHECK(recorder.wants_image(10.5));
}

TEST_CASE("the store summarises a flight: outcome, duration, relocalizations and losses") {
  TempDir dir;
  FlightStore store(dir.path());
  const Route route = two_keyframe_route();
  const std::string id = recorded(store, &route, [&](FlightRecorder& recorder) {
    recorder.tick(0.5, {}, {}, repeat_step(0, ""));
    recorder.tick(2.0, {}, {}, repeat_step(3, "localized"));
    CHECK(store.summary(recorder.id()).outcome == "recording");
    recorder.tick(4.25, {}, {}, repeat_step(5, "lost"));
    recorder.finish("aborted", "lost for too long");
  });
  const FlightSummary s = store.summary(id);
  CHECK_THAT(id, Catch::EndsWith("-repeat"));
  CHECK(s.outcome == "aborted");
  CHECK(s.reason == "lost for too long");
  CHECK(s.ticks == 3);
  CHECK(s.duration_s == 3.75);
  REQUIRE(s.relocalized.size() == 1);
  CHECK(s.relocalized[0].tick == 1);
  CHECK(s.relocalized[0].t_s == 2.0);
  CHECK(s.relocalized[0].keyframe == 3);
  REQUIRE(s.lost.size() == 1);
  CHECK(s.lost[0].keyframe == 5);
  CHECK(s.bytes == std::filesystem::file_size(store.path(id)));
  CHECK_FALSE(s.recording);
}

TEST_CASE("a page of ticks runs from its first index up to but not including its last, at most the limit") {
  TempDir dir;
  FlightStore store(dir.path());
  std::string id;
  {
    auto recorder = store.start(repeat_header());
    id = recorder->id();
    for (int i = 0; i < 10; ++i) recorder->tick(i, {}, {}, repeat_step(i, ""));
  }
  const auto page = store.ticks(id, 3, 7, 100);
  REQUIRE(page.size() == 4);
  CHECK(page.front().index == 3);
  CHECK(page.back().index == 6);
  CHECK(store.ticks(id, 3, 7, 2).size() == 2);
  CHECK(store.ticks(id, 20, 30, 100).empty());
}

TEST_CASE("a flight being recorded cannot be deleted, and a finished one can") {
  TempDir dir;
  FlightStore store(dir.path());
  auto recorder = store.start(repeat_header());
  const std::string id = recorder->id();
  CHECK_THROWS_MATCHES(store.remove(id), StoreError, Catch::Predicate<StoreError>([](const StoreError& e) {
                         return e.kind == StoreError::Kind::in_use;
                       }));
  recorder.reset();
  store.remove(id);
  CHECK_FALSE(std::filesystem::exists(store.path(id)));
  CHECK_THROWS_MATCHES(store.remove(id), StoreError, Catch::Predicate<StoreError>([](const StoreError& e) {
                         return e.kind == StoreError::Kind::not_found;
                       }));
  CHECK_THROWS_AS(store.remove("../x"), StoreError);
}

TEST_CASE("starting a flight prunes the oldest until the folder fits the budget, never one being recorded") {
  TempDir dir;
  const std::vector<std::uint8_t> filler(1000, 0);
  std::filesystem::create_directories(dir.path() / "flights");
  for (const char* id : {"20260101-000000-000-repeat", "20260102-000000-000-repeat", "20260103-000000-000-teach"})
    test::write_bytes(dir.path() / "flights" / (std::string(id) + ".flight"), filler);
  FlightStoreConfig config;
  config.budget_bytes = 2500;  // three files of 1000 bytes: the oldest goes
  const FlightStore store(dir.path(), config);
  auto recording = store.start(repeat_header());
  CHECK_FALSE(std::filesystem::exists(store.path("20260101-000000-000-repeat")));
  CHECK(std::filesystem::exists(store.path("20260102-000000-000-repeat")));
  config.budget_bytes = 0;
  const FlightStore tight(dir.path(), config);
  CHECK(tight.prune() == std::vector<std::string>{"20260102-000000-000-repeat", "20260103-000000-000-teach"});
  CHECK(std::filesystem::exists(store.path(recording->id())));
}

TEST_CASE("a flight that alone outgrows the budget stops recording and says so") {
  TempDir dir;
  FlightStoreConfig config;
  config.budget_bytes = 1 << 20;
  const FlightStore store(dir.path(), config);
  auto recorder = store.start(repeat_header());
  const std::vector<std::uint8_t> jpeg(300000, 0xD8);
  for (int i = 0; i < 5 && recorder->recording(); ++i) recorder->image(i, jpeg);
  CHECK_FALSE(recorder->recording());
  const auto error = recorder->take_error();
  REQUIRE(error.has_value());
  CHECK_THAT(*error, Catch::Contains("outgrew the flights' budget of 1048576 bytes"));
}

TEST_CASE("the store lists flights oldest first, a file that is not a flight as unreadable") {
  TempDir dir;
  FlightStore store(dir.path());
  std::string first, second;
  first = store.start(repeat_header())->id();
  second = store.start(repeat_header())->id();
  test::write_text(store.dir() / "20200101-000000-000-teach.flight", "garbage");
  const auto flights = store.list();
  REQUIRE(flights.size() == 3);
  CHECK(flights[0].id == "20200101-000000-000-teach");
  CHECK(flights[0].outcome == "unreadable");
  CHECK_THAT(flights[0].reason, Catch::Contains("not a semvtr flight file"));
  CHECK(flights[0].bytes == 7);
  CHECK(flights[1].id == first);
  CHECK(flights[2].id == second);
  CHECK(flights[1].outcome == "interrupted");
  store.remove(flights[0].id);
  CHECK(store.list().size() == 2);
}

}  // namespace semvtr

namespace semvtr {

TEST_CASE("a flight started in the same millisecond as another lists after it", "[flights]") {
  TempDir dir;
  FlightStore store(dir.path());
  const std::string id = store.start(repeat_header())->id();
  // The second id of a millisecond takes "-2": its file name sorts first ('-' < '.'), its id after.
  std::filesystem::copy_file(store.path(id), store.path("20260101-000000-000-repeat-2"));
  std::filesystem::rename(store.path(id), store.path("20260101-000000-000-repeat"));
  const auto flights = store.list();
  REQUIRE(flights.size() == 2);
  CHECK(flights[0].id == "20260101-000000-000-repeat");
  CHECK(flights[1].id == "20260101-000000-000-repeat-2");
  FlightStoreConfig none;
  none.budget_bytes = 0;
  CHECK(FlightStore(dir.path(), none).prune().front() == "20260101-000000-000-repeat");
}

}  // namespace semvtr

namespace semvtr {
namespace {

Mission::Step in_state(MissionState state, bool localized) {
  Mission::Step s = repeat_step(4, "");
  s.state = state;
  s.repeat->state = state;
  s.repeat->localized = localized;
  return s;
}

}  // namespace

TEST_CASE("a timeline bands the ticks by state, a repeating tick that is not localized as lost",
          "[flights][timeline]") {
  TempDir dir;
  FlightStore store(dir.path());
  const Route route = two_keyframe_route();
  const std::string id = recorded(store, &route, [](FlightRecorder& recorder) {
    const std::vector<std::pair<MissionState, bool>> states = {
        {MissionState::relocalizing, false}, {MissionState::relocalizing, false}, {MissionState::repeating, true},
        {MissionState::repeating, true},     {MissionState::repeating, true},     {MissionState::repeating, false},
        {MissionState::repeating, false},    {MissionState::finished, false}};
    for (std::size_t i = 0; i < states.size(); ++i)
      recorder.tick(10 + 0.5 * double(i), {}, full_vehicle(), in_state(states[i].first, states[i].second));
    recorder.finish("finished", "reached the end");
  });
  const FlightTimeline tl = store.timeline(id);
  CHECK(tl.ticks == 8);
  CHECK(tl.first_s == 10);
  CHECK(tl.last_s == 13.5);
  const std::vector<std::tuple<std::string, std::int64_t, std::int64_t>> expected = {
      {"relocalizing", 0, 1}, {"repeating", 2, 4}, {"lost", 5, 6}, {"finished", 7, 7}};
  REQUIRE(tl.bands.size() == expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    CHECK(tl.bands[i].state == std::get<0>(expected[i]));
    CHECK(tl.bands[i].from_tick == std::get<1>(expected[i]));
    CHECK(tl.bands[i].to_tick == std::get<2>(expected[i]));
    CHECK(tl.bands[i].from_s == 10 + 0.5 * double(std::get<1>(expected[i])));
  }
  REQUIRE(tl.samples.size() == 8);
  CHECK(tl.samples[2].keyframe == 4);
  CHECK(tl.samples[2].score == 0.5);  // repeat_step's match: velocity 0.97, score 0.5
  CHECK(tl.samples[2].pose->x == 1.0 / 3);
  CHECK(tl.route_path.size() == route.keyframes.size());
}

TEST_CASE("a timeline keeps at most max_samples ticks, evenly spread, the first and the last among them",
          "[flights][timeline]") {
  TempDir dir;
  FlightStore store(dir.path());
  std::string id;
  {
    auto recorder = store.start(repeat_header());
    id = recorder->id();
    for (int i = 0; i < 10; ++i) recorder->tick(i, {}, {}, repeat_step(i, ""));
  }
  const FlightTimeline tl = read_flight_timeline(store.path(id), 4);
  REQUIRE(tl.samples.size() == 4);
  for (std::size_t i = 0; i < 4; ++i) CHECK(tl.samples[i].tick == std::int64_t(3 * i));  // 9 ticks apart / 3
}

TEST_CASE("the image nearest a time is found, the earlier on a tie, and read back byte for byte",
          "[flights][timeline]") {
  TempDir dir;
  FlightStore store(dir.path());
  const std::vector<std::uint8_t> a = {0xFF, 0xD8, 1, 2, 3}, b = {0xFF, 0xD8, 4, 5};
  std::string id;
  {
    auto recorder = store.start(repeat_header());
    id = recorder->id();
    recorder->tick(1.0, {}, {}, repeat_step(0, ""));
    recorder->image(1.0, a);
    recorder->tick(2.0, {}, {}, repeat_step(1, ""));
    recorder->image(2.0, b);
  }
  const FlightTimeline tl = store.timeline(id);
  REQUIRE(tl.images.size() == 2);
  for (const auto& [t, want] :
       std::vector<std::pair<double, double>>{{1.4, 1.0}, {1.5, 1.0}, {1.6, 2.0}, {-5, 1.0}, {9, 2.0}}) {
    INFO(t);
    CHECK(nearest_image(tl, t)->t_s == want);
  }
  CHECK(nearest_image(FlightTimeline{}, 1.0) == nullptr);
  CHECK(store.image(id, 1.2)->jpeg == a);
  CHECK(store.image(id, 1.9)->jpeg == b);
  CHECK(store.image(id, 1.9)->t_s == 2.0);
}

TEST_CASE("an image place that no longer holds an image record is refused as corrupt", "[flights][timeline]") {
  TempDir dir;
  FlightStore store(dir.path());
  std::string id;
  {
    auto recorder = store.start(repeat_header());
    id = recorder->id();
    recorder->tick(1.0, {}, {}, repeat_step(0, ""));
    recorder->image(1.0, {0xFF, 0xD8});
  }
  FlightImageRef ref = store.timeline(id).images.at(0);
  ref.offset = 16;  // the header record's
  CHECK_THROWS_WITH(read_flight_image(store.path(id), ref), Catch::Contains("no whole image record at byte 16"));
  ref.offset = 1u << 30;  // past the end
  CHECK_THROWS_AS(read_flight_image(store.path(id), ref), StoreError);
}

}  // namespace semvtr

namespace semvtr {
namespace {

// A 3 x 4 window (keyframes 5..7, four observations) with runs of zeros, a half, values outside
// 0..1, its best line and an active prior.
HeatmapWindow small_window() {
  HeatmapWindow w;
  w.first_keyframe = 5;
  w.rows = 3, w.cols = 4, w.bin = 1;
  w.values = {0, 0, 0, 1.0f, 0.5f, 0, 0.2f, -1, 2, 0, 0, 0};
  w.best = MatchResult{true, KeyframeIndex{6}, 0.75, 0.625, 0.5, 1.5, true, true, 4};
  w.prior = {true, 6.25, 1.5};
  return w;
}

// Overwrites the CRC of the record at `offset` in `bytes` to match its payload.
void fix_crc(std::vector<std::uint8_t>& bytes, std::size_t offset) {
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + offset, 4);  // little-endian host, as the CI's
  const std::uint32_t crc = crc32(bytes.data() + offset + 8, length);
  std::memcpy(bytes.data() + offset + 4, &crc, 4);
}

// A repeat of one tick at t_s and small_window() after it, on a route of 8 keyframes.
std::string one_heatmap_flight(const FlightStore& store, double t_s) {
  return recorded(store, nullptr, [t_s](FlightRecorder& recorder) {
    recorder.tick(t_s, {}, {}, repeat_step(6, ""));
    recorder.heatmap(small_window(), 8);
  });
}

}  // namespace

TEST_CASE("a heatmap reads back with its cells in steps of 1 in 255, its best line and prior exact",
          "[flights][heatmap]") {
  TempDir dir;
  FlightStore store(dir.path());
  const std::string id = one_heatmap_flight(store, 3.5);
  const FlightTimeline tl = store.timeline(id);
  REQUIRE(tl.heatmaps.size() == 1);
  CHECK(tl.heatmaps[0].tick == 0);
  CHECK(tl.heatmaps[0].t_s == 3.5);
  const FlightHeatmap h = read_flight_heatmap(store.path(id), tl.heatmaps[0]);
  CHECK(h.tick == 0);
  CHECK(h.t_s == 3.5);
  CHECK(h.route_size == 8);
  CHECK(h.window.first_keyframe == 5);
  CHECK(h.window.rows == 3);
  CHECK(h.window.cols == 4);
  CHECK(h.window.bin == 1);
  // 0.5 * 255 = 127.5 rounds to 128, 0.2 * 255 = 51, -1 and 2 clamp to 0 and 255.
  const std::vector<float> want = {0, 0, 0, 1, 128 / 255.0f, 0, 51 / 255.0f, 0, 1, 0, 0, 0};
  CHECK(h.window.values == want);
  REQUIRE(h.window.best.has_value());
  CHECK(h.window.best->index.value == 6);
  CHECK(h.window.best->velocity == 0.75);
  CHECK(h.window.best->score == 0.625);
  CHECK(h.window.best->localized);
  CHECK(h.window.best->experience == -1);  // not kept
  CHECK(h.window.prior.active);
  CHECK(h.window.prior.center == 6.25);
  CHECK(h.window.prior.sigma == 1.5);
}

TEST_CASE("a 3 by 4 heatmap with a best line, a prior and three runs of zeros takes 107 bytes", "[flights][heatmap]") {
  std::vector<std::uint8_t> bytes;
  FlightRecorder recorder(std::make_unique<MemorySink>(&bytes), repeat_header(), nullptr);
  recorder.tick(1.0, {}, {}, repeat_step(6, ""));
  const std::size_t before = bytes.size();
  recorder.heatmap(small_window(), 8);
  // frame 8; type 1, tick 4, t_s 8, route size 4, first 4, bin 4, rows 2, cols 2, flags 1;
  // best 41 (flags 1, keyframe 4, four f64 32, observations 4); prior 16; cells 12:
  // (0,3) 255 128 (0,1) 51 (0,1) 255 (0,3).
  CHECK(bytes.size() - before == 8 + 30 + 41 + 16 + 12);
  CHECK(recorder.bytes() == bytes.size());
}

TEST_CASE("heatmaps are wanted after every Nth tick, once each, never at 0", "[flights][heatmap]") {
  std::vector<std::uint8_t> bytes;
  FlightRecorderConfig config;
  config.heatmap_every_ticks = 2;
  FlightRecorder recorder(std::make_unique<MemorySink>(&bytes), repeat_header(), nullptr, config);
  CHECK_FALSE(recorder.wants_heatmap());  // no tick yet
  std::vector<bool> wanted;
  for (int i = 0; i < 5; ++i) {
    recorder.tick(i, {}, {}, repeat_step(i, ""));
    wanted.push_back(recorder.wants_heatmap());
    if (wanted.back()) recorder.heatmap(small_window(), 8);
    CHECK_FALSE(recorder.wants_heatmap());  // recorded, or not due
  }
  CHECK(wanted == std::vector<bool>{true, false, true, false, true});
  config.heatmap_every_ticks = 0;
  FlightRecorder none(std::make_unique<MemorySink>(&bytes), repeat_header(), nullptr, config);
  none.tick(0, {}, {}, repeat_step(0, ""));
  CHECK_FALSE(none.wants_heatmap());
}

TEST_CASE("the heatmap at a time is the last recorded at or before it, none before the first", "[flights][heatmap]") {
  TempDir dir;
  FlightStore store(dir.path());
  const std::string id = recorded(store, nullptr, [](FlightRecorder& recorder) {
    for (const double t : {1.0, 1.5, 2.0}) {
      recorder.tick(t, {}, {}, repeat_step(0, ""));
      if (t != 1.5) recorder.heatmap(small_window(), 8);
    }
  });
  const FlightTimeline tl = store.timeline(id);
  REQUIRE(tl.heatmaps.size() == 2);
  CHECK(heatmap_at(tl, 0.99) == nullptr);
  for (const auto& [t, want] : std::vector<std::pair<double, std::int64_t>>{{1.0, 0}, {1.99, 0}, {2.0, 2}, {9, 2}}) {
    INFO(t);
    CHECK(heatmap_at(tl, t)->tick == want);
  }
  CHECK(heatmap_at(FlightTimeline{}, 1.0) == nullptr);
}

TEST_CASE("a flight recorded before heatmaps reads whole with none", "[flights][heatmap]") {
  TempDir dir;
  test::write_bytes(dir.path() / "old.flight", three_tick_flight(two_keyframe_route()));  // no heatmap records
  const FlightTimeline tl = read_flight_timeline(dir.path() / "old.flight");
  CHECK(tl.ticks == 3);
  CHECK(tl.heatmaps.empty());
  CHECK(tl.problems.empty());
  CHECK(heatmap_at(tl, tl.last_s) == nullptr);
}

TEST_CASE("a heatmap record that fails its CRC is skipped and named, the ticks kept", "[flights][heatmap]") {
  TempDir dir;
  FlightStore store(dir.path());
  const std::string id = recorded(store, nullptr, [](FlightRecorder& recorder) {
    recorder.tick(1.0, {}, {}, repeat_step(0, ""));
    recorder.heatmap(small_window(), 8);
    recorder.tick(2.0, {}, {}, repeat_step(1, ""));
  });
  const FlightHeatmapRef ref = store.timeline(id).heatmaps.at(0);
  std::vector<std::uint8_t> bytes = test::read_bytes(store.path(id));
  bytes[ref.offset + 8 + 20] ^= 0x40;  // inside its payload
  test::write_bytes(dir.path() / "f.flight", bytes);
  const FlightTimeline tl = read_flight_timeline(dir.path() / "f.flight");
  CHECK(tl.ticks == 2);
  CHECK(tl.heatmaps.empty());
  REQUIRE(tl.problems.size() == 1);
  CHECK_THAT(tl.problems[0], Catch::Contains("fails its CRC check"));
}

TEST_CASE("a heatmap whose cells run past its shape, or a place that holds none, is refused as corrupt",
          "[flights][heatmap]") {
  TempDir dir;
  FlightStore store(dir.path());
  const std::string id = one_heatmap_flight(store, 1.0);
  FlightHeatmapRef ref = store.timeline(id).heatmaps.at(0);
  std::vector<std::uint8_t> bytes = test::read_bytes(store.path(id));
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + ref.offset, 4);
  bytes[ref.offset + 8 + length - 1] = 200;  // the last run of zeros: 3 -> 200, past the 12 cells
  fix_crc(bytes, ref.offset);
  test::write_bytes(dir.path() / "f.flight", bytes);
  CHECK_THROWS_WITH(read_flight_heatmap(dir.path() / "f.flight", ref), Catch::Contains("runs past its cells"));
  ref.offset = 16;  // the header record's
  CHECK_THROWS_WITH(read_flight_heatmap(store.path(id), ref), Catch::Contains("no whole heatmap record at byte 16"));
}

}  // namespace semvtr
