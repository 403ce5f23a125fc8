#pragma once
// Connections counted in two pools, so that strangers cannot keep the operator out. A new
// connection is unauthenticated until one of its requests presents a valid token; only then does
// it take one of the authenticated slots (none free: 503). Unauthenticated connections have a
// small pool of their own, and when it is full a new one evicts the oldest: idle or trickling
// strangers hold no slot an operator's connection needs, and cannot refuse it one either.

#include <functional>
#include <list>
#include <memory>
#include <mutex>

namespace semvtr::server::detail {

class ConnectionPools;

// One connection's place in the pools, released when its session ends.
class ConnectionSlot {
 public:
  ~ConnectionSlot();
  ConnectionSlot(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(const ConnectionSlot&) = delete;

  // Moves into the authenticated pool; false when that is full or this slot was evicted.
  bool authenticate();
  bool authenticated() const;
  // What closes the connection when a newer one evicts it (at once if that already happened):
  // called once, from any thread, never after authenticate() succeeded.
  void on_evict(std::function<void()> evict);

 private:
  friend class ConnectionPools;
  enum class State { unauthenticated, authenticated, evicted };
  explicit ConnectionSlot(std::shared_ptr<ConnectionPools> pools) : pools_(std::move(pools)) {}

  std::shared_ptr<ConnectionPools> pools_;
  State state_ = State::unauthenticated;        // guarded by the pools' mutex
  std::list<ConnectionSlot*>::iterator place_;  // in the unauthenticated list
  std::function<void()> evict_;
};

class ConnectionPools : public std::enable_shared_from_this<ConnectionPools> {
 public:
  ConnectionPools(int max_authenticated, int max_unauthenticated);
  // A new, unauthenticated connection; evicts the oldest unauthenticated one when their pool is
  // full.
  std::unique_ptr<ConnectionSlot> admit();
  int authenticated() const;
  int unauthenticated() const;

 private:
  friend class ConnectionSlot;
  mutable std::mutex mutex_;
  std::list<ConnectionSlot*> unauthenticated_;  // oldest first
  int authenticated_ = 0;
  const int max_authenticated_, max_unauthenticated_;
};

}  // namespace semvtr::server::detail
