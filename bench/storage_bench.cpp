// Route store speed: the keyframe codec, CRC32, loading a long route, every thumbnail of a route,
// one durable append.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>
#include <string>

#include "scratch_dir.hpp"
#include "semvtr/storage/route_store.hpp"

namespace {

using namespace semvtr;
namespace fs = std::filesystem;

Keyframe sample_keyframe(int seed, int objects) {
  Keyframe k;
  k.timestamp_s = 0.18 * seed;
  k.T_world_body = Pose{0.1 * seed, 0.2, 1.2, 0.01 * seed};
  for (int i = 0; i < objects; ++i)
    k.scene.objects.push_back(Detection{(seed + 11 * i) % 80, "", Box{12.3f * i, 40.7f, 200.1f + i, 300.9f}, 0.8f});
  return k;
}

using bench::ScratchDir;

void BM_EncodeKeyframe8(benchmark::State& state) {
  const Keyframe k = sample_keyframe(1, 8);
  for (auto _ : state) benchmark::DoNotOptimize(encode_record(k));
}
BENCHMARK(BM_EncodeKeyframe8);

void BM_DecodeKeyframe8(benchmark::State& state) {
  const std::vector<std::uint8_t> payload = encode_keyframe(sample_keyframe(1, 8));
  for (auto _ : state) benchmark::DoNotOptimize(decode_keyframe(payload.data(), payload.size()));
}
BENCHMARK(BM_DecodeKeyframe8);

void BM_Crc32(benchmark::State& state) {
  const std::vector<std::uint8_t> bytes(static_cast<std::size_t>(state.range(0)), 0xA5);
  for (auto _ : state) benchmark::DoNotOptimize(crc32(bytes.data(), bytes.size()));
  state.SetBytesProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Crc32)->Arg(131)->Arg(1 << 20);

void BM_LoadRoute(benchmark::State& state) {
  ScratchDir dir("storage-bench");
  RouteStore store(dir.path());
  Route route;
  route.camera = {856, 480};
  for (int i = 0; i < state.range(0); ++i) route.keyframes.push_back(sample_keyframe(i, 8));
  store.save("long", route, nlohmann::json::object());
  for (auto _ : state) benchmark::DoNotOptimize(store.load("long"));
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["file_bytes"] = static_cast<double>(fs::file_size(dir.path() / "routes/long/keyframes.bin"));
}
BENCHMARK(BM_LoadRoute)->Arg(290)->Arg(10'000)->Unit(benchmark::kMillisecond);

// A route of 290 keyframes with N experiences (issue 20's bar: 10 load in under 5 ms): the
// route and every experience, as a repeat loads them.
void BM_LoadExperiences(benchmark::State& state) {
  ScratchDir dir("storage-bench");
  RouteStore store(dir.path());
  Route route;
  route.camera = {856, 480};
  for (int i = 0; i < 290; ++i) route.keyframes.push_back(sample_keyframe(i, 8));
  store.save("long", route, nlohmann::json::object());
  Experience e;
  for (int i = 0; i < 290; ++i) e.keyframes.push_back(sample_keyframe(i + 7, 8));
  for (int n = 0; n < state.range(0); ++n) store.keep_experience("long", e);
  for (auto _ : state) {
    benchmark::DoNotOptimize(store.load("long"));
    benchmark::DoNotOptimize(store.load_experiences("long"));
  }
}
BENCHMARK(BM_LoadExperiences)->Arg(0)->Arg(1)->Arg(10)->Unit(benchmark::kMillisecond);

// The console fetching every thumbnail of a route, one request each; `fresh` makes a new store
// per request (nothing remembered between requests: what every request cost before the cache).
void all_thumbnails(benchmark::State& state, bool fresh) {
  ScratchDir dir("storage-bench");
  RouteStore store(dir.path());
  auto writer = store.create("thumbs", "thumbs", {856, 480}, nlohmann::json::object());
  std::vector<std::uint8_t> thumb(4000, 0xD8);  // 4 kB, starting with the JPEG SOI marker
  thumb[0] = 0xFF;
  for (int i = 0; i < state.range(0); ++i) writer->append(sample_keyframe(i, 8), thumb);
  writer->finish();
  for (auto _ : state)
    for (std::int64_t k = 0; k < state.range(0); ++k)
      benchmark::DoNotOptimize(fresh ? RouteStore(dir.path()).thumbnail("thumbs", k) : store.thumbnail("thumbs", k));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
void BM_AllThumbnails(benchmark::State& state) { all_thumbnails(state, false); }
void BM_AllThumbnailsUncached(benchmark::State& state) { all_thumbnails(state, true); }
BENCHMARK(BM_AllThumbnails)->Arg(300)->Arg(3000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AllThumbnailsUncached)->Arg(300)->Arg(3000)->Unit(benchmark::kMillisecond);

// One teach-time append: encode, write, fdatasync. Dominated by the file system.
void BM_AppendDurable(benchmark::State& state) {
  ScratchDir dir("storage-bench");
  RouteStore store(dir.path());
  auto writer = store.create("teach", "teach", {856, 480}, nlohmann::json::object());
  const Keyframe k = sample_keyframe(3, 8);
  for (auto _ : state) writer->append(k);
}
BENCHMARK(BM_AppendDurable)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
