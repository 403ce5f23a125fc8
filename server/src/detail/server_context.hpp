#pragma once
// What every session shares: the API, the hub, the limits and the connection count.

#include <atomic>
#include <memory>

#include "detail/api.hpp"
#include "semvtr/server/hub.hpp"
#include "semvtr/server/server.hpp"

namespace semvtr::server::detail {

struct ServerContext {
  ServerContext(Api& a, Hub& h, const ServerConfig& c) : api(a), hub(h), config(c) {}
  Api& api;
  Hub& hub;
  const ServerConfig& config;
  std::atomic<int> connections{0};
};

// One counted connection; the count drops when the session owning it ends.
class ConnectionSlot {
 public:
  explicit ConnectionSlot(std::shared_ptr<ServerContext> context) : context_(std::move(context)) { ++context_->connections; }
  ~ConnectionSlot() { --context_->connections; }
  ConnectionSlot(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(const ConnectionSlot&) = delete;

 private:
  std::shared_ptr<ServerContext> context_;
};

}  // namespace semvtr::server::detail
