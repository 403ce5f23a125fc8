#include "semvtr/server/hub.hpp"

#include <vector>

namespace semvtr::server {

std::string_view to_string(Channel channel) {
  static constexpr std::string_view names[kChannelCount] = {"state",   "telemetry", "detections", "match", "heatmap",
                                                            "control", "pose",      "log",        "reply", "video"};
  return names[static_cast<int>(channel)];
}

void Hub::join(const std::shared_ptr<Subscriber>& subscriber) {
  std::array<Message, kChannelCount> latest;
  {
    std::lock_guard lock(mutex_);
    subscribers_[subscriber.get()] = subscriber;
    latest = latest_;
  }
  for (int c = 0; c < kChannelCount; ++c) {
    const auto channel = static_cast<Channel>(c);
    if (latest[c] && is_latest_wins(channel) && subscriber->wants(channel)) subscriber->deliver(channel, latest[c]);
  }
}

void Hub::leave(const Subscriber* subscriber) {
  std::lock_guard lock(mutex_);
  subscribers_.erase(subscriber);
}

// Calls f on each live subscriber outside the lock (deliver may take a strand's queue lock).
template <class F> void Hub::for_each(F&& f) const {
  std::vector<std::weak_ptr<Subscriber>> copy;
  {
    std::lock_guard lock(mutex_);
    copy.reserve(subscribers_.size());
    for (const auto& [_, weak] : subscribers_) copy.push_back(weak);
  }
  for (const auto& weak : copy)
    if (auto s = weak.lock()) f(*s);
}

void Hub::publish(Channel channel, Message message) {
  if (is_latest_wins(channel)) {
    std::lock_guard lock(mutex_);
    latest_[static_cast<int>(channel)] = message;
  }
  for_each([&](Subscriber& s) {
    if (s.wants(channel)) s.deliver(channel, message);
  });
}

void Hub::publish(Channel channel, std::string message) {
  publish(channel, std::make_shared<const std::string>(std::move(message)));
}

std::size_t Hub::subscriber_count() const {
  std::lock_guard lock(mutex_);
  return subscribers_.size();
}

bool Hub::has_subscribers(Channel channel) const {
  bool any = false;
  for_each([&](Subscriber& s) { any = any || s.wants(channel); });
  return any;
}

std::size_t Hub::queued_bytes() const {
  std::size_t total = 0;
  for_each([&](Subscriber& s) { total += s.queued_bytes(); });
  return total;
}

void Hub::close_all() {
  for_each([](Subscriber& s) { s.close(); });
}

}  // namespace semvtr::server
