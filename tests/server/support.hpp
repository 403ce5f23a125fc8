#pragma once
// Test support for the server: a fake vehicle with a steady frame clock, a server on
// 127.0.0.1 with an ephemeral port and a temporary data folder, and Beast-based clients (their
// Beast code lives in client.cpp only).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "semvtr/drone/vehicle.hpp"
#include "semvtr/server/server.hpp"

namespace semvtr::test {

// Frames at `rate_hz` with a fixed scene (a chair and a tv), a small image, instant take-off.
// Without `with_detections` the frames carry only the image, as a real camera's do.
class FakeVehicle : public Vehicle {
 public:
  explicit FakeVehicle(double rate_hz = 30, bool with_image = true, bool with_detections = true);
  void takeoff() override;
  void land() override;
  void emergency() override;
  void command(const VelocityCommand& command) override;
  std::optional<Frame> next_frame(std::chrono::milliseconds timeout) override;
  Telemetry telemetry() const override;
  CameraSize camera() const override { return {320, 240}; }
  std::string describe() const override { return "fake vehicle"; }

  VelocityCommand last_command() const;
  std::uint64_t commands() const;
  int emergencies() const { return emergencies_; }
  void set_flying_state(FlyingState state);
  void set_alerts(std::vector<std::string> alerts);

 private:
  const double rate_hz_;
  const bool with_image_, with_detections_;
  mutable std::mutex mutex_;
  FlyingState state_ = FlyingState::landed;
  std::vector<std::string> alerts_;
  VelocityCommand last_;
  std::uint64_t commands_ = 0;
  std::atomic<int> emergencies_{0};
  std::chrono::steady_clock::time_point next_;
  double t_ = 0;
};

// A fresh folder under the system temp dir, removed at the end.
struct TempDir {
  TempDir();
  ~TempDir();
  std::filesystem::path path;
};

server::ServerConfig test_config(const std::filesystem::path& data_dir);

// A server on 127.0.0.1:<free port> with a fake vehicle (or the given one), started.
struct TestServer {
  using Tweak = std::function<void(server::ServerConfig&)>;
  explicit TestServer(std::shared_ptr<Vehicle> vehicle = nullptr, Tweak tweak = {},
                      server::FrameDetector detector = {});
  ~TestServer();
  TempDir dir;
  std::shared_ptr<Vehicle> vehicle;
  std::unique_ptr<server::Server> server;
  std::uint16_t port() const { return server->port(); }
  std::string op() const { return "Bearer " + server->operator_token(); }
  std::string obs() const { return "Bearer " + server->observer_token(); }
};

using Headers = std::vector<std::pair<std::string, std::string>>;

struct HttpResult {
  int status = 0;
  std::map<std::string, std::string> headers;  // lower-case names
  std::string body;
  nlohmann::json json() const;
};

// One request on a fresh connection (JSON content type when there is a body).
HttpResult http(std::uint16_t port, const std::string& method, const std::string& target,
                const std::string& authorization = "", const std::string& body = "", Headers headers = {});
// Writes raw bytes and returns whatever the server answers until it closes (or `timeout`).
std::string raw_exchange(std::uint16_t port, const std::string& bytes,
                         std::chrono::milliseconds timeout = std::chrono::milliseconds(3000));

// A bare TCP connection to 127.0.0.1 that sends only what it is told to (nothing: an idle
// client; half a request: a trickling one). Closed on destruction.
class RawConnection {
 public:
  // `receive_buffer_bytes` > 0 fixes the kernel receive buffer (a slow reader's).
  explicit RawConnection(std::uint16_t port, int receive_buffer_bytes = 0);
  ~RawConnection();
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;
  void send(const std::string& bytes);
  // Whether the server closes the connection within `timeout` (what it sends is dropped).
  bool closed_by_server(std::chrono::milliseconds timeout);
  // What arrives until the server closes or `timeout` passes, read `chunk` bytes at a time with
  // `pause` between reads.
  std::string read_slowly(std::size_t chunk, std::chrono::milliseconds pause, std::chrono::milliseconds timeout);

 private:
  int fd_ = -1;
};

// A WebSocket client on its own thread; messages queue up until read.
class WsClient {
 public:
  // Connects to ws://127.0.0.1:port/api/stream. `reading` false: never reads (a stalled
  // client), with a small receive buffer.
  WsClient(std::uint16_t port, Headers headers, bool reading = true);
  ~WsClient();
  bool connected() const { return connected_; }
  int refused_status() const { return refused_status_; }  // HTTP status when the upgrade failed
  std::optional<nlohmann::json> read(std::chrono::milliseconds timeout);
  // The next message of `type` within `timeout` (others are dropped).
  std::optional<nlohmann::json> read_type(const std::string& type, std::chrono::milliseconds timeout);
  void send(const std::string& text);
  bool closed_by_server() const { return closed_; }
  std::size_t received() const { return received_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool connected_ = false;
  int refused_status_ = 0;
  std::atomic<bool> closed_{false};
  std::atomic<std::size_t> received_{0};
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::string> messages_;
  friend struct Impl;
};

// Polls f every 20 ms until it returns true or `timeout` passes.
template <class F> bool eventually(F&& f, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return f();
}

// GET /api/status.
nlohmann::json server_status(std::uint16_t port, const std::string& authorization);
// Polls the status until `done(status)` or `timeout`; returns the last status.
template <class F>
nlohmann::json wait_status(std::uint16_t port, const std::string& authorization, F&& done,
                           std::chrono::milliseconds timeout) {
  nlohmann::json last;
  eventually(
      [&] {
        last = server_status(port, authorization);
        return done(last);
      },
      timeout);
  return last;
}

double percentile(std::vector<double> values, double p);

}  // namespace semvtr::test
