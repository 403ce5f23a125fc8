#include "server_harness.hpp"

#include <spawn.h>
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

extern char** environ;

namespace semvtr::bench {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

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

}  // namespace

int run_clients(unsigned short port, int n, const std::string& token, int seconds) {
  net::io_context ioc;
  const tcp::endpoint at(net::ip::make_address("127.0.0.1"), port);
  std::vector<std::unique_ptr<Observer>> observers;
  const std::string video_request =
      "GET /api/video.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " + token + "\r\n\r\n";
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

pid_t spawn_observers(const char* argv0, unsigned short port, int n, const std::string& token, int seconds) {
  const std::string p = std::to_string(port), count = std::to_string(n), s = std::to_string(seconds);
  std::vector<char*> child_argv = {const_cast<char*>(argv0),
                                   const_cast<char*>("--clients"),
                                   const_cast<char*>(p.c_str()),
                                   const_cast<char*>(count.c_str()),
                                   const_cast<char*>(token.c_str()),
                                   const_cast<char*>(s.c_str()),
                                   nullptr};
  pid_t child = 0;
  if (posix_spawn(&child, "/proc/self/exe", nullptr, nullptr, child_argv.data(), environ) != 0)
    throw std::runtime_error("cannot start the observers");
  return child;
}

int run_clients_if_asked(int argc, char** argv) {
  for (int i = 1; i + 4 < argc; ++i)
    if (std::string(argv[i]) == "--clients")
      return run_clients(static_cast<unsigned short>(std::stoi(argv[i + 1])), std::stoi(argv[i + 2]), argv[i + 3],
                         std::stoi(argv[i + 4]));
  return -1;
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double resident_mib() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // "VmRSS:  1234 kB"
  return 0;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

std::unique_ptr<server::Server> make_server(const std::filesystem::path& data, double time_scale,
                                            std::shared_ptr<SimulatedDrone>& drone) {
  const World world = default_world();
  SimulatedDroneOptions options;
  options.time_scale = time_scale;
  drone = std::make_shared<SimulatedDrone>(world, options);
  drone->start();
  server::ServerConfig config;
  config.port = 0;
  config.data_dir = data;
  config.io_threads = 1;
  auto server = std::make_unique<server::Server>(config, drone);
  server->start();
  return server;
}

std::string mission_state(server::Server& server) {
  return server.pipeline().status()["mission"]["state"].get<std::string>();
}

}  // namespace semvtr::bench
