#pragma once
// The hub: who is subscribed to which live stream. The pipeline publishes each message once,
// already serialised into a shared string, and the hub hands the same string to every
// subscriber, which queues it on its own strand (latest-wins per channel, so a slow client only
// loses freshness). Publishing never waits on a network client.

#include <array>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>

namespace semvtr::server {

// One live stream. `log` (the operator's log and the routes_changed events) and `reply` keep
// their order (bounded in bytes); every other channel keeps only its newest message.
enum class Channel : int { state, telemetry, detections, match, heatmap, control, pose, log, reply, video };
constexpr int kChannelCount = 10;
std::string_view to_string(Channel channel);
// Channels a subscriber keeps only the newest message of.
constexpr bool is_latest_wins(Channel c) { return c != Channel::log && c != Channel::reply; }

using Message = std::shared_ptr<const std::string>;

// A connection that receives messages (a WebSocket or MJPEG session). deliver() and close()
// are called from any thread and must only post work to the subscriber's own strand.
class Subscriber {
 public:
  virtual ~Subscriber() = default;
  virtual bool wants(Channel channel) const = 0;
  virtual void deliver(Channel channel, Message message) = 0;
  virtual void close() = 0;
  // Bytes waiting in this subscriber's queue (an approximate, thread-safe reading).
  virtual std::size_t queued_bytes() const = 0;
};

class Hub {
 public:
  // A new subscriber first receives the newest message of every latest-wins channel it wants.
  void join(const std::shared_ptr<Subscriber>& subscriber);
  void leave(const Subscriber* subscriber);

  void publish(Channel channel, Message message);
  void publish(Channel channel, std::string message);

  std::size_t subscriber_count() const;
  bool has_subscribers(Channel channel) const;
  std::size_t queued_bytes() const;  // sum over subscribers
  void close_all();                  // asks every subscriber to close

 private:
  template <class F> void for_each(F&& f) const;

  mutable std::mutex mutex_;
  std::unordered_map<const Subscriber*, std::weak_ptr<Subscriber>> subscribers_;
  std::array<Message, kChannelCount> latest_;
};

}  // namespace semvtr::server
