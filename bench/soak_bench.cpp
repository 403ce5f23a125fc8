// The operator server for a long time: teach (the simulator's autopilot) and repeat, over and
// over, with observers streaming throughout. What it tells: whether memory grows, whether the
// control loop loses ticks, whether missions start failing as the hours pass. Not part of CI.
//
// usage: soak_bench [--minutes M (60)] [--observers N (5)] [--time-scale K (1)] [--keep-routes R (3)]
// Prints one line per cycle and a summary table for docs/benchmarks.md.

#include <signal.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "semvtr/storage/route_store.hpp"
#include "server_harness.hpp"

namespace {

using namespace std::chrono_literals;
using namespace semvtr::bench;
using Clock = std::chrono::steady_clock;

struct Options {
  double minutes = 60;
  int observers = 5;
  double time_scale = 1;
  int keep_routes = 3;  // older soak routes are removed, so the disk does not fill
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--minutes" && has_value)
      o.minutes = std::stod(argv[++i]);
    else if (a == "--observers" && has_value)
      o.observers = std::stoi(argv[++i]);
    else if (a == "--time-scale" && has_value)
      o.time_scale = std::stod(argv[++i]);
    else if (a == "--keep-routes" && has_value)
      o.keep_routes = std::stoi(argv[++i]);
    else
      throw std::invalid_argument("usage: soak_bench [--minutes M] [--observers N] [--time-scale K] [--keep-routes R]");
  }
  return o;
}

// The ticks since the last call: how many, and how many came later than 1.5 nominal periods.
class TickWatch {
 public:
  TickWatch(semvtr::server::Server& server, double nominal_ms) : server_(server), nominal_ms_(nominal_ms) {
    last_ = server_.pipeline().tick_stats().ticks;
  }
  void sample() {
    const auto stats = server_.pipeline().tick_stats();
    const std::size_t n = std::min<std::size_t>(stats.ticks - last_, stats.periods_ms.size());
    for (std::size_t i = stats.periods_ms.size() - n; i < stats.periods_ms.size(); ++i) {
      const double p = stats.periods_ms[i];
      late += p > 1.5 * nominal_ms_;
      longest_ms = std::max(longest_ms, p);
    }
    ticks += stats.ticks - last_;
    last_ = stats.ticks;
  }
  std::uint64_t ticks = 0, late = 0;
  double longest_ms = 0;

 private:
  semvtr::server::Server& server_;
  double nominal_ms_;
  std::uint64_t last_ = 0;
};

// Waits for `done` while sampling the ticks every second.
template <class F> bool wait_sampling(TickWatch& watch, F&& done, std::chrono::seconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    watch.sample();
    if (done()) return true;
    std::this_thread::sleep_for(1s);
  }
  return false;
}

bool ended(const std::string& state) { return state == "finished" || state == "aborted" || state == "idle"; }

}  // namespace

int main(int argc, char** argv) {
  if (const int child = run_clients_if_asked(argc, argv); child >= 0) return child;
  Options o;
  try {
    o = parse(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  const auto data = std::filesystem::temp_directory_path() / ("semvtr-soak-" + std::to_string(::getpid()));
  std::shared_ptr<semvtr::SimulatedDrone> drone;
  auto server = make_server(data, o.time_scale, drone);
  const double nominal_ms = 1000.0 / drone->world().detector.rate_hz / o.time_scale;
  const auto teach_limit = std::chrono::seconds(static_cast<int>(300 / o.time_scale) + 30);
  const pid_t child = spawn_observers(argv[0], server->port(), o.observers, server->observer_token(),
                                      static_cast<int>(o.minutes * 60) + 600);
  std::this_thread::sleep_for(3s);
  TickWatch watch(*server, nominal_ms);
  const auto t0 = Clock::now();
  const double rss0 = resident_mib();
  double rss_after_first = 0, rss_max = rss0;
  std::map<std::string, int> outcomes;
  int cycles = 0, teach_failures = 0;
  std::vector<std::string> routes;
  while (std::chrono::duration<double>(Clock::now() - t0).count() < o.minutes * 60) {
    const std::string name = "soak " + std::to_string(++cycles);
    server->pipeline().reset_simulator();
    const auto route = server->pipeline().teach(name, semvtr::server::Pilot::autopilot);
    wait_sampling(
        watch, [&] { return mission_state(*server) == "teaching"; }, 20s);
    const bool taught = wait_sampling(
        watch, [&] { return mission_state(*server) == "idle"; }, teach_limit);
    if (!taught) {
      ++teach_failures;
      server->pipeline().stop_mission("soak: the teach did not end");
      continue;
    }
    routes.push_back(route.id);
    server->pipeline().reset_simulator();
    server->pipeline().repeat(route.id, std::nullopt, nlohmann::json::object());
    wait_sampling(
        watch, [&] { return mission_state(*server) != "idle"; }, 20s);
    wait_sampling(
        watch, [&] { return ended(mission_state(*server)); }, 4 * teach_limit);
    const std::string outcome = mission_state(*server);
    ++outcomes[outcome];
    if (!ended(outcome)) server->pipeline().stop_mission("soak: the repeat did not end");
    while (static_cast<int>(routes.size()) > o.keep_routes) {
      semvtr::RouteStore(data).remove(routes.front());  // as `semvtr route remove` would
      routes.erase(routes.begin());
    }
    const double rss = resident_mib();
    if (cycles == 1) rss_after_first = rss;
    rss_max = std::max(rss_max, rss);
    std::printf("cycle %d at %.1f min: repeat %s, RSS %.1f MiB, ticks %llu (late %llu, longest %.0f ms)\n", cycles,
                std::chrono::duration<double>(Clock::now() - t0).count() / 60, outcome.c_str(), rss,
                static_cast<unsigned long long>(watch.ticks), static_cast<unsigned long long>(watch.late),
                watch.longest_ms);
    std::fflush(stdout);
  }
  const double minutes = std::chrono::duration<double>(Clock::now() - t0).count() / 60;
  const double rss_end = resident_mib();
  const double expected_ticks = minutes * 60 * 1000 / nominal_ms;
  server->stop();
  drone->stop();
  kill(child, SIGTERM);
  waitpid(child, nullptr, 0);
  std::filesystem::remove_all(data);

  std::printf(
      "\n| minutes | cycles | repeats finished | other outcomes | teach failures | ticks (expected) | late > 1.5 "
      "periods | longest period | RSS start / after cycle 1 / end / max |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  std::string others;
  for (const auto& [k, v] : outcomes)
    if (k != "finished") others += k + " " + std::to_string(v) + " ";
  std::printf("| %.1f | %d | %d | %s | %d | %llu (%.0f) | %llu | %.0f ms | %.1f / %.1f / %.1f / %.1f MiB |\n", minutes,
              cycles, outcomes["finished"], others.empty() ? "-" : others.c_str(), teach_failures,
              static_cast<unsigned long long>(watch.ticks), expected_ticks, static_cast<unsigned long long>(watch.late),
              watch.longest_ms, rss0, rss_after_first, rss_end, rss_max);
  std::printf("observers: %d, time scale %.1f, nominal period %.1f ms\n", o.observers, o.time_scale, nominal_ms);
  return 0;
}
