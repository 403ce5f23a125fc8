// The operator server under load: does the control loop keep its period while 20 observers
// stream (WebSocket + MJPEG each)? Teaches a route with the simulator's autopilot,
// then repeats it and measures the pipeline's tick periods and the server
// process's CPU, first with no client, then with N observers. The observers run in a child
// process (this binary with --clients) so that their CPU is not counted. CPU is the server
// process's (networking, pipeline, video encoder and the simulator with its renderer), as a
// share of one core.
//
// usage: server_bench [--observers N] [--seconds S]

#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "semvtr/drone/simulated_drone.hpp"
#include "semvtr/server/server.hpp"
#include "semvtr/server/simulator_control.hpp"

extern char** environ;

namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// ---- the observers (child process) ----------------------------------------------------------

struct Observer {
  explicit Observer(net::io_context& ioc) : ws(ioc), video(ioc) {}
  websocket::stream<tcp::socket> ws;
  beast::flat_buffer buffer;
  tcp::socket video;
  std::array<char, 65536> chunk{};
  std::size_t ws_bytes = 0, ws_messages = 0, video_bytes = 0;
  void read_ws() {
    ws.async_read(buffer, [this](beast::error_code ec, std::size_t n) {
      if (ec) return;
      ws_bytes += n;
      ++ws_messages;
      buffer.consume(buffer.size());
      read_ws();
    });
  }
  void read_video() {
    video.async_read_some(net::buffer(chunk), [this](beast::error_code ec, std::size_t n) {
      if (ec) return;
      video_bytes += n;
      read_video();
    });
  }
};

int run_clients(unsigned short port, int n, const std::string& token, int seconds) {
  net::io_context ioc;
  const tcp::endpoint at(net::ip::make_address("127.0.0.1"), port);
  std::vector<std::unique_ptr<Observer>> observers;
  const std::string video_request = "GET /api/video.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " + token + "\r\n\r\n";
  for (int i = 0; i < n; ++i) {
    auto o = std::make_unique<Observer>(ioc);
    o->ws.next_layer().connect(at);
    o->ws.set_option(websocket::stream_base::decorator(
        [token](websocket::request_type& r) { r.set(beast::http::field::authorization, "Bearer " + token); }));
    o->ws.handshake("127.0.0.1:" + std::to_string(port), "/api/stream");
    o->video.connect(at);
    net::write(o->video, net::buffer(video_request));
    o->read_ws();
    o->read_video();
    observers.push_back(std::move(o));
  }
  ioc.run_for(std::chrono::seconds(seconds));
  std::size_t ws = 0, messages = 0, video = 0;
  for (const auto& o : observers) ws += o->ws_bytes, messages += o->ws_messages, video += o->video_bytes;
  std::printf("observers: %d, each received %.1f WebSocket messages/s (%.1f kB/s) and %.1f kB/s of MJPEG\n", n,
              double(messages) / n / seconds, ws / 1e3 / n / seconds, video / 1e3 / n / seconds);
  return 0;
}

// ---- the server side ------------------------------------------------------------------------

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * (v.size() - 1))];
}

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

std::unique_ptr<semvtr::server::Server> make_server(const std::filesystem::path& data, double time_scale,
                                                    std::shared_ptr<semvtr::SimulatedDrone>& drone) {
  const semvtr::World world = semvtr::default_world();
  semvtr::SimulatedDroneOptions options;
  options.time_scale = time_scale;
  drone = std::make_shared<semvtr::SimulatedDrone>(world, options);
  drone->start();
  semvtr::server::ServerConfig config;
  config.port = 0;
  config.data_dir = data;
  config.io_threads = 1;
  auto server = std::make_unique<semvtr::server::Server>(config, drone, world, semvtr::server::make_simulator_control(drone));
  server->start();
  return server;
}

template <class F>
bool wait_for(F&& f, std::chrono::seconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    if (f()) return true;
    std::this_thread::sleep_for(100ms);
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  int observers = 20, seconds = 10;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--clients" && i + 4 < argc)
      return run_clients(std::stoi(argv[i + 1]), std::stoi(argv[i + 2]), argv[i + 3], std::stoi(argv[i + 4]));
    if (a == "--observers" && i + 1 < argc) observers = std::stoi(argv[++i]);
    else if (a == "--seconds" && i + 1 < argc) seconds = std::stoi(argv[++i]);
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

  const std::string port = std::to_string(server->port()), n = std::to_string(observers),
                    token = server->observer_token(), run_s = std::to_string(seconds + 4);
  std::vector<char*> child_argv = {argv[0], const_cast<char*>("--clients"), const_cast<char*>(port.c_str()),
                                   const_cast<char*>(n.c_str()), const_cast<char*>(token.c_str()),
                                   const_cast<char*>(run_s.c_str()), nullptr};
  pid_t child = 0;
  if (posix_spawn(&child, "/proc/self/exe", nullptr, nullptr, child_argv.data(), environ) != 0) {
    std::cerr << "server_bench: cannot start the observers\n";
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
  std::printf("| %-22s | %6s | %7s | %7s | %7s | %7s | %7s | %7s |\n", "clients", "ticks", "p50 ms", "p99 ms",
              "max ms", "jit p50", "jit p99", "CPU");
  std::printf("|%s|%s|%s|%s|%s|%s|%s|%s|\n", std::string(24, '-').c_str(), std::string(8, '-').c_str(),
              std::string(9, '-').c_str(), std::string(9, '-').c_str(), std::string(9, '-').c_str(),
              std::string(9, '-').c_str(), std::string(9, '-').c_str(), std::string(9, '-').c_str());
  report("none", quiet, nominal_ms);
  report((std::to_string(observers) + " observers (WS+MJPEG)").c_str(), loaded, nominal_ms);
  server->stop();
  drone->stop();
  if (!std::getenv("SEMVTR_BENCH_KEEP")) std::filesystem::remove_all(data);
  else std::printf("data kept in %s\n", data.c_str());
  return 0;
}
