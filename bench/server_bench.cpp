// The operator server under load: does the control loop keep its period while 20 observers
// stream (WebSocket + MJPEG each)? Teaches a route with the simulator's autopilot,
// then repeats it and measures the pipeline's tick periods and the server
// process's CPU, first with no client, then with N observers. The observers run in a child
// process (this binary with --clients) so that their CPU is not counted. CPU is the server
// process's (networking, pipeline, video encoder and the simulator with its renderer), as a
// share of one core.
//
// usage: server_bench [--observers N] [--seconds S]

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "server_harness.hpp"

namespace {

using namespace std::chrono_literals;
using namespace semvtr::bench;
using Clock = std::chrono::steady_clock;

struct Window {
  std::vector<double> periods_ms;
  double cpu_share = 0;  // of one core
};

void print_state(semvtr::server::Server& server, const char* when) {
  const auto st = server.pipeline().status();
  std::printf("%s: mission %s, keyframe %s, drone %s at %s\n", when, st["mission"]["state"].get<std::string>().c_str(),
              st["mission"]["keyframe"].dump().c_str(), st["drone"]["flying_state"].get<std::string>().c_str(),
              st["drone"]["pose"].dump().c_str());
}

Window measure(semvtr::server::Server& server, std::chrono::seconds duration) {
  const auto ticks0 = server.pipeline().tick_stats().ticks;
  const double cpu0 = cpu_seconds();
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(duration);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const auto stats = server.pipeline().tick_stats();
  const std::size_t n = std::min<std::size_t>(stats.ticks - ticks0, stats.periods_ms.size());
  Window w;
  w.periods_ms.assign(stats.periods_ms.end() - std::ptrdiff_t(n), stats.periods_ms.end());
  w.cpu_share = (cpu_seconds() - cpu0) / wall;
  return w;
}

void report(const char* label, const Window& w, double nominal_ms) {
  std::vector<double> jitter;
  for (double p : w.periods_ms) jitter.push_back(std::abs(p - nominal_ms));
  std::printf("| %-22s | %6zu | %7.1f | %7.1f | %7.1f | %7.2f | %7.2f | %6.0f%% |\n", label, w.periods_ms.size(),
              percentile(w.periods_ms, 0.5), percentile(w.periods_ms, 0.99),
              *std::max_element(w.periods_ms.begin(), w.periods_ms.end()), percentile(jitter, 0.5),
              percentile(jitter, 0.99), 100 * w.cpu_share);
}

}  // namespace

int main(int argc, char** argv) {
  int observers = 20, seconds = 10;
  if (const int child = run_clients_if_asked(argc, argv); child >= 0) return child;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--observers" && i + 1 < argc)
      observers = std::stoi(argv[++i]);
    else if (a == "--seconds" && i + 1 < argc)
      seconds = std::stoi(argv[++i]);
    else {
      std::cerr << "usage: server_bench [--observers N] [--seconds S]\n";
      return 2;
    }
  }
  const auto data = std::filesystem::temp_directory_path() / ("semvtr-server-bench-" + std::to_string(::getpid()));
  std::shared_ptr<semvtr::SimulatedDrone> drone;

  {  // a route to repeat: the autopilot, in real time like the repeat
    auto server = make_server(data, 1.0, drone);
    server->pipeline().teach("bench loop", semvtr::server::Pilot::autopilot);
    wait_for([&] { return server->pipeline().status()["mission"]["state"] == "teaching"; }, 10s);
    if (!wait_for([&] { return server->pipeline().status()["mission"]["state"] == "idle"; }, 120s)) {
      std::cerr << "server_bench: the teach did not end\n";
      return 1;
    }
    server->stop();
    drone->stop();
  }
  auto server = make_server(data, 1.0, drone);
  std::this_thread::sleep_for(2s);  // frames flowing
  server->pipeline().reset_simulator();
  server->pipeline().repeat("bench-loop", std::nullopt, nlohmann::json::object());
  wait_for([&] { return server->pipeline().status()["mission"]["state"] != "idle"; }, 10s);
  std::this_thread::sleep_for(2s);
  const double nominal_ms = 1000.0 / drone->world().detector.rate_hz;

  print_state(*server, "before the quiet window");
  const Window quiet = measure(*server, std::chrono::seconds(seconds));
  print_state(*server, "after the quiet window");

  pid_t child = 0;
  try {
    child = spawn_observers(argv[0], server->port(), observers, server->observer_token(), seconds + 4);
  } catch (const std::exception& e) {
    std::cerr << "server_bench: " << e.what() << "\n";
    return 1;
  }
  std::this_thread::sleep_for(3s);  // connected and streaming
  const Window loaded = measure(*server, std::chrono::seconds(seconds));
  print_state(*server, "after the loaded window");
  const auto state = server->pipeline().status()["mission"]["state"];
  if (const auto failure = drone->failure()) std::printf("simulator failure: %s\n", failure->c_str());
  waitpid(child, nullptr, 0);  // it prints what the observers received

  std::printf("pipeline period nominal %.1f ms (simulator at %.0f Hz), %d s windows, repeat state %s\n\n", nominal_ms,
              drone->world().detector.rate_hz, seconds, state.get<std::string>().c_str());
  std::printf("| %-22s | %6s | %7s | %7s | %7s | %7s | %7s | %7s |\n", "clients", "ticks", "p50 ms", "p99 ms", "max ms",
              "jit p50", "jit p99", "CPU");
  std::printf("|%s|%s|%s|%s|%s|%s|%s|%s|\n", std::string(24, '-').c_str(), std::string(8, '-').c_str(),
              std::string(9, '-').c_str(), std::string(9, '-').c_str(), std::string(9, '-').c_str(),
              std::string(9, '-').c_str(), std::string(9, '-').c_str(), std::string(9, '-').c_str());
  report("none", quiet, nominal_ms);
  report((std::to_string(observers) + " observers (WS+MJPEG)").c_str(), loaded, nominal_ms);
  server->stop();
  drone->stop();
  if (!std::getenv("SEMVTR_BENCH_KEEP"))
    std::filesystem::remove_all(data);
  else
    std::printf("data kept in %s\n", data.c_str());
  return 0;
}
