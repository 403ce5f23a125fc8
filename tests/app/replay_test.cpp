// Deterministic replay of a recorded simulated repeat: under its own configuration every decision
// comes back exactly; under another, the first difference is named; a damaged flight is read
// as far as it is whole or refused with the reason.

#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "experiment/experiment.hpp"
#include "semvtr/storage/flight_replay.hpp"
#include "semvtr/storage/flight_store.hpp"

using namespace semvtr;

namespace {

struct TempDir {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("semvtr-replay-test-" + std::to_string(std::random_device{}()));
  TempDir() { std::filesystem::create_directories(path); }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
};

const experiment::TeachResult& taught() {
  static const experiment::TeachResult t = experiment::teach(default_world(), Config{}, 1);
  return t;
}

Config tuned() {
  Config c;
  c.controller.gain = 9.0;  // not the default (8): the recorded configuration must be the one replayed
  return c;
}

// Records trial `seed` of the default world under `config`; returns the flight's file.
std::filesystem::path record_trial(const TempDir& dir, const Config& config, std::uint64_t seed,
                                   experiment::TrialResult* trial = nullptr, std::int64_t* ticks = nullptr) {
  const FlightStore store(dir.path);
  FlightHeader header;
  header.route_name = taught().route.name;
  header.config = to_json(config);
  header.camera = taught().route.camera;
  auto recorder = store.start(header, &taught().route);
  const auto result =
      experiment::run_trial(default_world(), taught().route, config, seed, nullptr, nullptr, recorder.get());
  if (trial) *trial = result;
  if (ticks) *ticks = recorder->ticks();
  return store.path(recorder->id());
}

}  // namespace

TEST_CASE("a recorded repeat replays with every decision identical", "[replay]") {
  TempDir dir;
  experiment::TrialResult trial;
  std::int64_t ticks = 0;
  const auto flight = record_trial(dir, tuned(), 1006, &trial, &ticks);
  REQUIRE(trial.outcome == "success");
  const ReplayResult result = replay_flight(flight);
  CHECK(result.ticks == ticks);
  // One observation per detector frame, but those of the camera's last 200 ms (3 frames at 15 Hz)
  // are still on their way to the mission when the trial ends.
  REQUIRE(default_world().camera.latency_ms == 200);
  REQUIRE(default_world().detector.rate_hz == 15);
  CHECK(result.ticks == trial.detector_frames - 3);
  CHECK(result.identical());
  CHECK(result.differing_ticks == 0);
  CHECK(result.problems.empty());
  const FlightSummary summary = FlightStore(dir.path).summary(flight.stem().string());
  CHECK(summary.outcome == "success");
  REQUIRE_FALSE(summary.relocalized.empty());
  CHECK(summary.relocalized.front().t_s == trial.relocalized_after_s);
}

TEST_CASE("replayed under another gain, the first difference is the forward command after the start", "[replay]") {
  TempDir dir;
  const auto flight = record_trial(dir, tuned(), 1006);
  Config other = tuned();
  other.controller.gain = 12.0;
  const ReplayResult result = replay_flight(flight, other);
  REQUIRE_FALSE(result.identical());
  // The gain acts once the repeat has localized: never on the first tick, on the command (the
  // forward speed is slowed by the yaw it asks for, and comes first).
  CHECK(result.first->tick > 0);
  INFO(result.first->field << ": " << result.first->recorded << " -> " << result.first->replayed);
  CHECK(result.first->field == "command.forward");
  CHECK(result.first->recorded != result.first->replayed);
  CHECK(result.differing_ticks > 0);
  CHECK(result.differing_ticks <= result.ticks - result.first->tick);
}

TEST_CASE("a flight cut in the middle of a tick replays the ticks before it, identical", "[replay]") {
  TempDir dir;
  const auto flight = record_trial(dir, tuned(), 1006);
  const auto size = std::filesystem::file_size(flight);
  std::filesystem::resize_file(flight, size / 2);
  const ReplayResult result = replay_flight(flight);
  CHECK(result.identical());
  CHECK(result.ticks > 0);
  REQUIRE(result.problems.size() == 1);
  CHECK_THAT(result.problems[0], Catch::Contains("the flight ends there"));
}

TEST_CASE("a file that is not a flight is refused with the reason, not a crash", "[replay]") {
  TempDir dir;
  std::ofstream(dir.path / "x.flight") << "SVTRKF01 not a flight";
  CHECK_THROWS_WITH(replay_flight(dir.path / "x.flight"), Catch::Contains("not a semvtr flight file"));
  CHECK_THROWS_AS(replay_flight(dir.path / "missing.flight"), StoreError);
}

namespace {

// Runs `semvtr replay ARGS`; returns its exit code, its stdout and stderr in `out`.
int semvtr_replay(const std::string& args, std::string& out) {
  const std::string command = std::string(SEMVTR_BINARY) + " replay " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  out.clear();
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("semvtr replay exits 0 when identical, 1 at a difference, 2 for what it cannot read", "[replay][cli]") {
  TempDir dir;
  const auto flight = record_trial(dir, tuned(), 1006);
  std::string out;
  CHECK(semvtr_replay(flight.string(), out) == 0);
  CHECK_THAT(out, Catch::StartsWith("identical: ") && Catch::Contains(" ticks replayed"));
  std::ofstream(dir.path / "gain.json") << R"({"controller": {"gain": 12}})";
  CHECK(semvtr_replay(flight.string() + " --config " + (dir.path / "gain.json").string(), out) == 1);
  CHECK_THAT(out, Catch::StartsWith("different: first at tick ") && Catch::Contains("command.forward recorded "));
  CHECK(semvtr_replay(flight.stem().string() + " --data " + dir.path.string() + " --json", out) == 0);
  CHECK(nlohmann::json::parse(out)["identical"] == true);
  std::ofstream(dir.path / "bad.json") << R"({"controller": {"gian": 12}})";
  CHECK(semvtr_replay(flight.string() + " --config " + (dir.path / "bad.json").string(), out) == 2);
  CHECK_THAT(out, Catch::Contains("gian"));
  CHECK(semvtr_replay((dir.path / "gain.json").string(), out) == 2);
  CHECK_THAT(out, Catch::Contains("not a semvtr flight file"));
  CHECK(semvtr_replay("no-such-flight --data " + dir.path.string(), out) == 2);
  CHECK_THAT(out, Catch::Contains("no such flight file"));
}
