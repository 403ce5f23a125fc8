#include "semvtr/server/server.hpp"

#include <cstdlib>
#include <iostream>
#include <thread>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include "detail/guard.hpp"
#include "detail/io_loop.hpp"
#include "detail/listener.hpp"
#include "detail/tokens.hpp"
#include "semvtr/datafiles/data_files.hpp"
#include "semvtr/storage/data_dir_lock.hpp"

#ifndef SEMVTR_VERSION
#define SEMVTR_VERSION "0.0.0"
#endif

namespace semvtr::server {

namespace fs = std::filesystem;
namespace net = boost::asio;

void detail::run_io(net::io_context& ioc) {
  // Asio lets run() go on after a handler threw, without restart().
  for (bool threw = true; threw;)
    threw = detail::guarded("io thread: a handler threw (its session ends, the server goes on)", [&] {
              ioc.run();
            }).has_value();
}

fs::path default_web_dir() {
  if (const char* env = std::getenv("SEMVTR_WEB_DIR"); env && *env) return env;
  return find_data_file(fs::path("web") / "index.html", "the console",
                        "set SEMVTR_DATA_DIR to a folder holding web/, or give --web DIR")
      .parent_path();
}

struct Server::Impl {
  Impl(ServerConfig c, std::shared_ptr<Vehicle> vehicle, FrameDetector detector)
      : config(std::move(c)),
        data_lock(config.data_dir),
        store(recovered_store(config.data_dir)),
        tokens(detail::Tokens::load_or_create(config.data_dir)),
        pipeline(vehicle, store, hub, with_world(config.pipeline, vehicle->simulator()), std::move(detector)),
        api(pipeline, store, tokens, config.web_dir.empty() ? default_web_dir() : config.web_dir, SEMVTR_VERSION),
        context(std::make_shared<detail::ServerContext>(api, hub, config)) {}

  // Recovery runs here, before the pipeline exists, so no teach of this process is under way.
  static RouteStore recovered_store(const fs::path& data_dir) {
    RouteStore store(data_dir);
    for (const std::string& line : store.recover().lines()) std::cerr << "semvtr serve: " << line << "\n";
    return store;
  }

  static PipelineConfig with_world(PipelineConfig p, const SimulatorControl* simulator) {
    if (simulator && p.world_name.empty()) p.world_name = simulator->world().name;
    return p;
  }

  ServerConfig config;
  DataDirLock data_lock;  // first: a second server on DATA fails before touching anything
  RouteStore store;
  detail::Tokens tokens;
  Hub hub;
  Pipeline pipeline;
  detail::Api api;
  net::io_context ioc;
  std::shared_ptr<detail::ServerContext> context;
  std::shared_ptr<detail::listener> listener;
  std::vector<std::thread> threads;
  bool started = false, stopped = false;
};

Server::Server(ServerConfig config, std::shared_ptr<Vehicle> vehicle, FrameDetector detector)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(vehicle), std::move(detector))) {}

Server::~Server() { stop(); }

void Server::start() {
  if (impl_->started) return;
  boost::system::error_code ec;
  const auto address = net::ip::make_address(impl_->config.bind_address, ec);
  if (ec) throw std::runtime_error("--bind " + impl_->config.bind_address + ": not an IP address");
  impl_->listener = std::make_shared<detail::listener>(impl_->ioc, detail::tcp::endpoint(address, impl_->config.port),
                                                       impl_->context);
  impl_->listener->run();
  impl_->started = true;
  for (int i = 0; i < std::max(1, impl_->config.io_threads); ++i)
    impl_->threads.emplace_back([this] { detail::run_io(impl_->ioc); });
  impl_->pipeline.start();
}

void Server::stop() {
  if (!impl_->started || impl_->stopped) return;
  impl_->stopped = true;
  impl_->pipeline.shutdown_flight(impl_->config.landing_timeout);
  impl_->pipeline.stop();
  impl_->listener->stop();
  impl_->hub.close_all();
  // Let the close frames go out, briefly.
  for (int i = 0; i < 20 && impl_->hub.subscriber_count() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  impl_->ioc.stop();
  for (auto& t : impl_->threads) t.join();
  impl_->threads.clear();
}

std::uint16_t Server::port() const { return impl_->listener ? impl_->listener->port() : impl_->config.port; }

std::string Server::base_url() const {
  std::string host = impl_->config.bind_address;
  if (host == "0.0.0.0" || host == "::") host = "127.0.0.1";
  if (host.find(':') != std::string::npos) host = "[" + host + "]";
  return "http://" + host + ":" + std::to_string(port());
}

std::string Server::operator_url() const { return base_url() + "/?token=" + impl_->tokens.operator_token(); }
std::string Server::observer_url() const { return base_url() + "/?token=" + impl_->tokens.observer_token(); }
const std::string& Server::operator_token() const { return impl_->tokens.operator_token(); }
const std::string& Server::observer_token() const { return impl_->tokens.observer_token(); }
Pipeline& Server::pipeline() { return impl_->pipeline; }
Hub& Server::hub() { return impl_->hub; }

std::vector<std::pair<std::string, std::string>> Server::routes() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& r : impl_->api.routes()) out.emplace_back(r.method, r.pattern);
  return out;
}

}  // namespace semvtr::server
