// One SequenceMatcher update (score column + line search) at routes of 290, 10,000 and 100,000
// keyframes, global and local, against the obvious dense baseline of the authors' method.
// Run: build/default/bench/matcher_bench --benchmark_min_time=0.2

#include <benchmark/benchmark.h>

#include <algorithm>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <random>

#include "detail/line_search.hpp"
#include "semvtr/core/angles.hpp"
#include "semvtr/core/route_audit.hpp"
#include "semvtr/core/sequence_matcher.hpp"
#include "semvtr/core/similarity.hpp"
#include "synthetic.hpp"

using namespace semvtr;

namespace {

struct Fixture {
  test::Corridor corridor;
  std::shared_ptr<const Route> route;
  std::vector<Scene> observations;  // a flight down the corridor from its middle
};

// 50 classes: a long route through varied places (a route of one class list would be worse).
const Fixture& fixture(int keyframes) {
  static std::map<int, Fixture> cache;
  auto it = cache.find(keyframes);
  if (it != cache.end()) return it->second;
  Fixture f;
  f.corridor = test::make_corridor(keyframes, 42, 50);
  f.route = std::make_shared<const Route>(f.corridor.teach(keyframes));
  std::mt19937_64 rng(7);
  const double start = keyframes / 2.0;
  for (int t = 0; t < 64; ++t)
    f.observations.push_back(f.corridor.observe(std::fmod(start + 0.9 * t, keyframes - 1.0), rng, 2.0, 0.9));
  return cache.emplace(keyframes, std::move(f)).first->second;
}

void BM_Global(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  MatcherConfig m;  // default: window 10
  m.local_search = false;
  SequenceMatcher matcher(f.route, m, SimilarityConfig{});
  std::size_t t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(matcher.add_observation(f.observations[t++ % f.observations.size()]));
  }
}

// Localizes on the first 20 observations (untimed), then times updates as the flight goes on:
// every update stays local (the corridor is flown at the taught pace); at the flight's end the
// matcher starts again from the first observation, untimed.
// `heading` gives the camera's heading at observation t (none by default).
void time_local_updates(benchmark::State& state, SequenceMatcher& matcher, const std::vector<Scene>& observations,
                        const std::function<std::optional<double>(std::size_t)>& heading = {}) {
  std::size_t t = 0;
  const auto at = [&](std::size_t i) { return heading ? heading(i) : std::nullopt; };
  const auto localize = [&] {
    for (t = 0; t < 20; ++t) matcher.add_observation(observations[t], at(t));
  };
  localize();
  if (!matcher.last() || !matcher.last()->localized) state.SkipWithError("did not localize");
  for (auto _ : state) {
    const auto r = matcher.add_observation(observations[t % observations.size()], at(t % observations.size()));
    if (++t % observations.size() == 0) {
      state.PauseTiming();
      matcher.reset();
      localize();
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(r);
  }
}

void BM_Local(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  SequenceMatcher matcher(f.route, MatcherConfig{}, SimilarityConfig{});
  time_local_updates(state, matcher, f.observations);
}

// Local updates with the turned scoring (MatcherConfig::score_turned_min_deg): Args(threshold
// in degrees, 0 off; the route). Route 0: taught facing 0 throughout, the drone yawed 10 deg (one
// bucket turned everywhere). Route 1: a corner turning 3 deg a keyframe from keyframe 150 to
// 90 deg, the drone 8 deg ahead of the taught heading where it is (a bucket per keyframe there).
void BM_LocalTurned(benchmark::State& state) {
  const Fixture& f = fixture(290);
  Route route = *f.route;
  const bool corner = state.range(1) == 1;
  const auto taught_deg = [corner](double k) { return corner ? std::clamp(3.0 * (k - 150.0), 0.0, 90.0) : 0.0; };
  for (std::size_t k = 0; k < route.size(); ++k)
    route.keyframes[k].heading_rad = deg_to_rad(taught_deg(static_cast<double>(k)));
  MatcherConfig m;
  m.score_turned_min_deg = static_cast<double>(state.range(0));
  SequenceMatcher matcher(std::make_shared<const Route>(std::move(route)), m, SimilarityConfig{});
  time_local_updates(state, matcher, f.observations, [&](std::size_t t) -> std::optional<double> {
    return deg_to_rad(taught_deg(290 / 2.0 + 0.9 * static_cast<double>(t)) + (corner ? 8.0 : 10.0));
  });
}

// Local updates on a route carrying N experiences (each the teach seen again, boxes jittered):
// every cell is the best of N + 1 scenes.
void BM_LocalExperiences(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  Route route = *f.route;
  std::mt19937_64 rng(11);
  for (int e = 0; e < state.range(1); ++e) {
    Experience x;
    for (int k = 0; k < static_cast<int>(route.size()); ++k) {
      Keyframe seen;
      seen.scene = f.corridor.observe(k, rng, 3.0, 0.9);
      x.keyframes.push_back(std::move(seen));
    }
    route.experiences.push_back(std::move(x));
  }
  SequenceMatcher matcher(std::make_shared<const Route>(std::move(route)), MatcherConfig{}, SimilarityConfig{});
  time_local_updates(state, matcher, f.observations);
}

// The fixture's route carrying `count` experiences, each the teach seen again (boxes jittered).
std::shared_ptr<const Route> with_experiences(const Fixture& f, int count) {
  Route route = *f.route;
  std::mt19937_64 rng(11);
  for (int e = 0; e < count; ++e) {
    Experience x;
    x.keyframes.resize(route.size());
    for (std::size_t k = 0; k < route.size(); ++k) x.keyframes[k].scene = f.corridor.observe(k, rng, 3.0, 0.9);
    route.experiences.push_back(std::move(x));
  }
  return std::make_shared<const Route>(std::move(route));
}

// The experiences' cost as the matcher reads them: Args(experiences, experiences_followed; 0
// every experience everywhere, experience_probe_every). Each iteration relocalizes untimed on
// 20 observations, runs `warm` local updates untimed, then times the local updates after them
// (44 - warm); "update" is the time of one.
void time_followed(benchmark::State& state, std::size_t warm) {
  const Fixture& f = fixture(290);
  MatcherConfig m;
  m.experiences_followed = static_cast<int>(state.range(1));
  m.experience_probe_every = static_cast<int>(state.range(2));
  SequenceMatcher matcher(with_experiences(f, static_cast<int>(state.range(0))), m, SimilarityConfig{});
  const std::size_t start = 20 + warm;
  for (auto _ : state) {
    state.PauseTiming();
    matcher.reset();
    for (std::size_t t = 0; t < start; ++t) matcher.add_observation(f.observations[t]);
    if (!matcher.last() || !matcher.last()->localized) state.SkipWithError("did not localize");
    state.ResumeTiming();
    for (std::size_t t = start; t < f.observations.size(); ++t)
      benchmark::DoNotOptimize(matcher.add_observation(f.observations[t]));
  }
  state.counters["update"] =
      benchmark::Counter(static_cast<double>(f.observations.size() - start),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// The 44 local updates right after the relocalization (a global search, which reads every
// experience everywhere and so leaves little of the local search's data in the caches).
void BM_ExperiencesFollowed(benchmark::State& state) { time_followed(state, 0); }

// The last 22 of them: the local search's data back in the caches.
void BM_ExperiencesWarm(benchmark::State& state) { time_followed(state, 22); }

// The authors' method done the straightforward way: window 5, slopes -2..4 step 0.25, best-match
// scene score against every keyframe for the new observation, every line summed.
void BM_BruteForce(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  MatcherConfig m = Config::named("paper").matcher;
  SimilarityConfig s = Config::named("paper").similarity;
  const int n = static_cast<int>(f.route->size());
  std::vector<detail::SparseColumn> window;
  std::size_t t = 0;
  for (auto _ : state) {
    detail::SparseColumn col;
    col.lo = 0, col.hi = n;
    const Scene& obs = f.observations[t++ % f.observations.size()];
    for (int k = 0; k < n; ++k) {
      const float v = scene_similarity(obs, f.route->keyframes[static_cast<std::size_t>(k)].scene, s);
      if (v > 0) col.index.push_back(k), col.score.push_back(v);
    }
    window.push_back(std::move(col));
    if (static_cast<int>(window.size()) > m.window) window.erase(window.begin());
    benchmark::DoNotOptimize(detail::brute_force_lines(window, n, m, PriorBand{}));
  }
}

// The route audit (route_audit.hpp): the whole self-similarity of a route, each keyframe scored
// against every other as the matcher scores an observation, and the findings. Few classes make
// the columns dense (every keyframe shares a class with every other): the worst case.
void BM_Audit(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Route route = test::make_corridor(n, 42, static_cast<int>(state.range(1))).teach(n);
  for (auto _ : state) benchmark::DoNotOptimize(audit_route(route, Config{}));
}

}  // namespace

BENCHMARK(BM_Audit)->Args({290, 50})->Args({3000, 50})->Args({3000, 3})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Global)->Arg(290)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Local)->Arg(290)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LocalTurned)->Args({0, 0})->Args({5, 0})->Args({0, 1})->Args({5, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LocalExperiences)->Args({290, 0})->Args({290, 1})->Args({290, 10})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExperiencesFollowed)
    ->Args({0, 1, 1})
    ->Args({1, 1, 1})
    ->Args({10, 1, 1})
    ->Args({10, 1, 4})
    ->Args({10, 1, 8})
    ->Args({10, 0, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExperiencesWarm)
    ->Args({0, 1, 1})
    ->Args({1, 1, 1})
    ->Args({10, 1, 4})
    ->Args({10, 1, 1000000})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BruteForce)->Arg(290)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
