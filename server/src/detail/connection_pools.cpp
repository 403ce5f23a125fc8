#include "detail/connection_pools.hpp"

#include <algorithm>

namespace semvtr::server::detail {

ConnectionPools::ConnectionPools(int max_authenticated, int max_unauthenticated)
    : max_authenticated_(std::max(1, max_authenticated)), max_unauthenticated_(std::max(1, max_unauthenticated)) {}

std::unique_ptr<ConnectionSlot> ConnectionPools::admit() {
  std::unique_ptr<ConnectionSlot> slot(new ConnectionSlot(shared_from_this()));
  std::function<void()> evict;
  {
    std::lock_guard lock(mutex_);
    if (static_cast<int>(unauthenticated_.size()) >= max_unauthenticated_) {
      ConnectionSlot* oldest = unauthenticated_.front();
      unauthenticated_.pop_front();
      oldest->state_ = ConnectionSlot::State::evicted;
      evict = std::move(oldest->evict_);
    }
    slot->place_ = unauthenticated_.insert(unauthenticated_.end(), slot.get());
  }
  if (evict) evict();  // outside the lock: it posts to the evicted session's strand
  return slot;
}

int ConnectionPools::authenticated() const {
  std::lock_guard lock(mutex_);
  return authenticated_;
}

int ConnectionPools::unauthenticated() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(unauthenticated_.size());
}

ConnectionSlot::~ConnectionSlot() {
  std::lock_guard lock(pools_->mutex_);
  if (state_ == State::authenticated) --pools_->authenticated_;
  if (state_ == State::unauthenticated) pools_->unauthenticated_.erase(place_);
}

bool ConnectionSlot::authenticate() {
  std::lock_guard lock(pools_->mutex_);
  if (state_ != State::unauthenticated) return state_ == State::authenticated;
  if (pools_->authenticated_ >= pools_->max_authenticated_) return false;
  pools_->unauthenticated_.erase(place_);
  ++pools_->authenticated_;
  state_ = State::authenticated;
  evict_ = nullptr;
  return true;
}

bool ConnectionSlot::authenticated() const {
  std::lock_guard lock(pools_->mutex_);
  return state_ == State::authenticated;
}

void ConnectionSlot::on_evict(std::function<void()> evict) {
  {
    std::lock_guard lock(pools_->mutex_);
    if (state_ != State::evicted) {
      evict_ = std::move(evict);
      return;
    }
  }
  evict();
}

}  // namespace semvtr::server::detail
