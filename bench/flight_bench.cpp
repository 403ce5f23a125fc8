// The flight recorder's cost per tick (issue 18): encoding a typical repeat tick alone, and
// appending it to a flight file as the server does (one write per tick, no sync); the bytes a
// tick takes; reading a page of ticks back.

#include <benchmark/benchmark.h>

#include <string>

#include "scratch_dir.hpp"
#include "semvtr/storage/flight_store.hpp"

namespace {

using namespace semvtr;

// A repeat tick as the Bebop's repeats have them: 8 objects seen, heading, altitude and velocity
// known, a new match, the controller's explanation of 6 matched objects.
struct TypicalTick {
  std::vector<Detection> detections;
  VehicleState vehicle{std::nullopt, 0.3, 1.2, WorldVelocity{0.2, 0.05}};
  Mission::Step step;
  TypicalTick() {
    for (int i = 0; i < 8; ++i)
      detections.push_back({56 + i, "chair", Box{12.3f * i, 40.7f, 200.1f + i, 300.9f}, 0.8f});
    step.state = MissionState::repeating;
    step.command = {0.25, -0.05, 0.01, 0.1};
    RepeatStep r;
    r.state = MissionState::repeating;
    r.command = step.command;
    r.observation = r.localized = true;
    r.keyframe = KeyframeIndex{120};
    r.match = MatchResult{true, KeyframeIndex{120}, 1.0, 0.8, 0.7, 1.4, true, true, 30};
    for (int i = 0; i < 6; ++i) r.control.explanation.push_back({i, 120, i, 0.01 * i, 0.02, -0.03});
    step.repeat = r;
  }
};

using bench::ScratchDir;

struct NullSink : FlightSink {
  void append(const std::vector<std::uint8_t>& bytes) override { benchmark::DoNotOptimize(bytes.data()); }
  void sync() override {}
};

FlightHeader header() {
  FlightHeader h;
  h.config = {{"profile", "default"}};
  h.camera = {856, 480};
  return h;
}

void report_bytes(benchmark::State& state, const FlightRecorder& recorder, std::uint64_t start) {
  state.counters["bytes_per_tick"] =
      static_cast<double>(recorder.bytes() - start) / static_cast<double>(std::max<std::int64_t>(1, recorder.ticks()));
}

void BM_FlightTickEncode(benchmark::State& state) {
  const TypicalTick t;
  FlightRecorder recorder(std::make_unique<NullSink>(), header(), nullptr);
  const std::uint64_t start = recorder.bytes();
  double time = 0;
  for (auto _ : state) recorder.tick(time += 1.0 / 15, t.detections, t.vehicle, t.step);
  report_bytes(state, recorder, start);
}
BENCHMARK(BM_FlightTickEncode);

void BM_FlightTickToFile(benchmark::State& state) {
  const TypicalTick t;
  ScratchDir dir("flight-bench");
  FlightStore store(dir.path());
  auto recorder = store.start(header());
  const std::uint64_t start = recorder->bytes();
  double time = 0;
  for (auto _ : state) recorder->tick(time += 1.0 / 15, t.detections, t.vehicle, t.step);
  report_bytes(state, *recorder, start);
}
BENCHMARK(BM_FlightTickToFile);

// A flight of `ticks` typical ticks (15 Hz); returns its id.
std::string record_flight(const FlightStore& store, int ticks) {
  const TypicalTick t;
  auto recorder = store.start(header());
  for (int i = 0; i < ticks; ++i) recorder->tick(i / 15.0, t.detections, t.vehicle, t.step);
  return recorder->id();
}

// GET /api/flights/{id}/ticks: a page of 500 ticks read from a 10,000-tick flight's start.
void BM_FlightReadPage(benchmark::State& state) {
  ScratchDir dir("flight-bench");
  const FlightStore store(dir.path());
  const std::string id = record_flight(store, 10000);
  for (auto _ : state) benchmark::DoNotOptimize(store.ticks(id, 0, 500, 500));
}
BENCHMARK(BM_FlightReadPage)->Unit(benchmark::kMillisecond);

// GET /api/flights/{id}: the first summary reads the whole flight (here 10,000 ticks, 11
// minutes at 15 Hz); later ones (`remembered`), and each row of GET /api/flights, only stat it.
void BM_FlightSummary(benchmark::State& state) {
  ScratchDir dir("flight-bench");
  const std::string id = record_flight(FlightStore(dir.path()), 10000);
  const FlightStore remembering(dir.path());
  for (auto _ : state) {
    if (state.range(0))
      benchmark::DoNotOptimize(remembering.summary(id));
    else
      benchmark::DoNotOptimize(FlightStore(dir.path()).summary(id));  // a fresh store remembers nothing
  }
}
BENCHMARK(BM_FlightSummary)->ArgName("remembered")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
