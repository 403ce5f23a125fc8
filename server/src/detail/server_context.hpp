#pragma once
// What every session shares: the API, the hub, the limits and the connection pools.

#include <memory>

#include "detail/api.hpp"
#include "detail/connection_pools.hpp"
#include "semvtr/server/hub.hpp"
#include "semvtr/server/server.hpp"

namespace semvtr::server::detail {

struct ServerContext {
  ServerContext(Api& a, Hub& h, const ServerConfig& c)
      : api(a),
        hub(h),
        config(c),
        pools(std::make_shared<ConnectionPools>(c.max_connections, c.max_unauthenticated_connections)) {}
  Api& api;
  Hub& hub;
  const ServerConfig& config;
  std::shared_ptr<ConnectionPools> pools;
};

}  // namespace semvtr::server::detail
