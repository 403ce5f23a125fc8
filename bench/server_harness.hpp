#pragma once
// What the server benchmarks share: a server on the simulator, observers streaming from it in a
// child process (so that their CPU is not the server's), and small measuring helpers.

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "semvtr/drone/simulated_drone.hpp"
#include "semvtr/server/server.hpp"

namespace semvtr::bench {

// The child's side: `n` observers (WebSocket stream + MJPEG video each) for `seconds`, then a
// line with what they received. For `this_binary --clients PORT N TOKEN SECONDS`.
int run_clients(unsigned short port, int n, const std::string& token, int seconds);
// Starts this binary as that child; throws std::runtime_error when it cannot.
pid_t spawn_observers(const char* argv0, unsigned short port, int n, const std::string& token, int seconds);
// When argv asks for the child's side, runs it and returns its exit status; else -1.
int run_clients_if_asked(int argc, char** argv);

double cpu_seconds();                                     // of this process, user + system
double resident_mib();                                    // VmRSS of this process
double percentile(std::vector<double> values, double p);  // p in 0..1, nearest rank below

// The default world's simulator behind a server on an ephemeral port, one I/O thread.
std::unique_ptr<server::Server> make_server(const std::filesystem::path& data, double time_scale,
                                            std::shared_ptr<SimulatedDrone>& drone);
std::string mission_state(server::Server& server);

template <class F> bool wait_for(F&& f, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

}  // namespace semvtr::bench
