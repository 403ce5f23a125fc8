#pragma once
// Accepts connections, each on its own strand, and hands them to an http_session. A failing
// accept (no descriptors left) is retried after a back-off of 50 ms doubling to 1 s.

#include <chrono>
#include <memory>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>

#include "detail/server_context.hpp"

namespace semvtr::server::detail {

namespace net = boost::asio;
using tcp = net::ip::tcp;

class listener : public std::enable_shared_from_this<listener> {
 public:
  // Throws std::runtime_error when the endpoint cannot be bound.
  listener(net::io_context& ioc, tcp::endpoint endpoint, std::shared_ptr<ServerContext> context);
  void run();
  void stop();  // no more accepts
  std::uint16_t port() const { return port_; }

 private:
  void do_accept();
  void on_accept(boost::system::error_code ec, tcp::socket socket);

  static constexpr std::chrono::milliseconds kFirstBackoff{50}, kMaxBackoff{1000};  // after a failed accept

  net::io_context& ioc_;
  tcp::acceptor acceptor_;
  net::steady_timer retry_;
  std::chrono::milliseconds backoff_{0};
  std::shared_ptr<ServerContext> context_;
  std::uint16_t port_ = 0;
};

// Implemented by http_session.cpp (the only place that needs Beast's HTTP).
void start_http_session(tcp::socket&& socket, std::shared_ptr<ServerContext> context,
                        std::unique_ptr<ConnectionSlot> slot);

}  // namespace semvtr::server::detail
