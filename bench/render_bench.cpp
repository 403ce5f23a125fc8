// The simulator's camera picture: milliseconds per 856x480 frame along photo-arena's teach path
// (pictures; photo-arena-dim adds exposure, tint, two spots and sensor noise) and sfu-arena's
// (flat boxes), one OpenCV thread. An experiment renders about 20,000 frames per run.
// Needs ../shared/worlds and Debian's tuxpaint-stamps-default.
// Run: build/default/bench/render_bench --benchmark_min_time=0.5

#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>

#include "semvtr/drone/simulator.hpp"
#include "semvtr/drone/teach_path.hpp"

namespace {

using namespace semvtr;

const std::string kWorlds = std::string(SEMVTR_SHARED_DIR) + "/worlds/";

// Renders poses every 5 cm along the teach path, in order, as a teach flight would.
void render_path(benchmark::State& state, const std::string& world_file) {
  cv::setNumThreads(1);
  const World world = load_world(kWorlds + world_file);
  const std::vector<Pose> poses = TeachPath(world.teach).sample(0.05);
  Simulator sim(world, 1);
  std::size_t i = 0;
  for (auto _ : state) {
    sim.reset(poses[i++ % poses.size()], FlyingState::hovering);
    benchmark::DoNotOptimize(sim.render().data);
  }
  state.counters["poses"] = static_cast<double>(poses.size());
}

}  // namespace

BENCHMARK_CAPTURE(render_path, photo_arena, "photo-arena.json")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render_path, photo_arena_dim, "photo-arena-dim.json")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render_path, sfu_arena_boxes, "sfu-arena.json")->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
