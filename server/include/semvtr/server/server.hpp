#pragma once
// The operator server: HTTP REST API, WebSocket live streams and MJPEG video (docs/api.md) in
// front of the mission pipeline, on one Asio io_context. listener -> http_session (upgrades) ->
// websocket_session / mjpeg_session, with the hub owning the subscribers.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "semvtr/drone/vehicle.hpp"
#include "semvtr/server/hub.hpp"
#include "semvtr/server/pipeline.hpp"

namespace semvtr::server {

struct ServerConfig {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 8080;                       // 0: any free port (tests)
  std::filesystem::path data_dir = "semvtr-data";  // routes and tokens
  std::filesystem::path web_dir;                   // static files of the console
  int io_threads = 1;                              // networking threads
  std::size_t max_body_bytes = 64 * 1024;          // bigger request bodies get 413
  std::size_t max_header_bytes = 8 * 1024;
  // Idle time allowed before a request is complete (connection closed after it).
  std::chrono::milliseconds request_timeout{10000};
  // A connection is unauthenticated until a request of it presents a valid token (Bearer or
  // cookie). Until then it gets a shorter deadline (the lesser of the two), one answer and
  // `Connection: close`, and a place in a pool of its own: a new connection beyond
  // max_unauthenticated_connections closes the oldest unauthenticated one, so strangers never
  // take the slots of authenticated clients.
  std::chrono::milliseconds first_request_timeout{5000};
  int max_unauthenticated_connections = 16;
  int max_connections = 64;  // authenticated connections; more get 503
  // A client not reading this long is closed: a response write, a WebSocket or MJPEG stream.
  std::chrono::milliseconds stall_timeout{10000};
  std::size_t log_queue_bytes = 64 * 1024;      // per WebSocket client, log and replies
  std::size_t max_client_message_bytes = 4096;  // WebSocket messages from a client
  // Kernel send buffer of streaming connections: fixed, so a stalled client's kernel memory
  // is bounded too and the stall is seen soon (0 keeps the system's autotuning).
  int stream_send_buffer_bytes = 256 * 1024;
  std::chrono::milliseconds landing_timeout{20000};  // shutdown waits this long for landed
  PipelineConfig pipeline;
};

class Server {
 public:
  // A simulator vehicle (Vehicle::simulator()) brings its world map and controls with it.
  Server(ServerConfig config, std::shared_ptr<Vehicle> vehicle, FrameDetector detector = {});
  ~Server();  // stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds and starts the networking threads and the pipeline. Throws std::runtime_error saying
  // which address could not be bound and why.
  void start();
  // Graceful: stops the mission, hovers, lands (waits up to landing_timeout), closes every
  // client and joins the threads. Idempotent.
  void stop();

  std::uint16_t port() const;        // the bound port (useful with port 0)
  std::string base_url() const;      // "http://127.0.0.1:8080"
  std::string operator_url() const;  // with ?token=
  std::string observer_url() const;
  const std::string& operator_token() const;
  const std::string& observer_token() const;
  Pipeline& pipeline();
  Hub& hub();
  // Every (method, path pattern) served, patterns as in OpenAPI: ("GET", "/api/routes/{id}").
  std::vector<std::pair<std::string, std::string>> routes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The console's folder: $SEMVTR_WEB_DIR, else the first web/ (holding index.html) of the data
// places (semvtr/datafiles/data_files.hpp); throws DataFileNotFound listing the places tried.
std::filesystem::path default_web_dir();

}  // namespace semvtr::server
