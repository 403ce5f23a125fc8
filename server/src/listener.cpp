#include "detail/listener.hpp"

#include "detail/guard.hpp"

#include <algorithm>
#include <iostream>

#include <boost/asio/strand.hpp>

namespace semvtr::server::detail {

listener::listener(net::io_context& ioc, tcp::endpoint endpoint, std::shared_ptr<ServerContext> context)
    : ioc_(ioc), acceptor_(ioc), retry_(ioc), context_(std::move(context)) {
  boost::system::error_code ec;
  const auto check = [&](const char* what) {
    if (ec)
      throw std::runtime_error("cannot listen on " + endpoint.address().to_string() + ":" +
                               std::to_string(endpoint.port()) + ": " + what + ": " + ec.message());
  };
  acceptor_.open(endpoint.protocol(), ec);
  check("open");
  acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  check("set_option");
  acceptor_.bind(endpoint, ec);
  check("bind");
  acceptor_.listen(net::socket_base::max_listen_connections, ec);
  check("listen");
  port_ = acceptor_.local_endpoint().port();
}

void listener::run() { do_accept(); }

void listener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    boost::system::error_code ec;
    self->retry_.cancel();
    self->acceptor_.close(ec);
  });
}

void listener::do_accept() {
  // Each connection gets its own strand.
  acceptor_.async_accept(net::make_strand(ioc_),
                         [self = shared_from_this()](boost::system::error_code ec, tcp::socket socket) {
                           self->on_accept(ec, std::move(socket));
                         });
}

void listener::on_accept(boost::system::error_code ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
  if (!ec) {
    backoff_ = {};
    // Admitted unauthenticated (the pools decide who is closed); the session registers how to
    // evict it before the next accept. A failure loses this connection, never the accept loop.
    guarded("accept", [&] { start_http_session(std::move(socket), context_, context_->pools->admit()); });
    return do_accept();
  }
  // Out of descriptors (or memory) the pending connection stays queued and would fail again at
  // once: wait, longer each time, so that the loop neither spins nor floods the log.
  backoff_ = std::clamp(backoff_ * 2, kFirstBackoff, kMaxBackoff);
  std::cerr << "semvtr serve: accept: " << ec.message() << " (next try in " << backoff_.count() << " ms)\n";
  retry_.expires_after(backoff_);
  retry_.async_wait([self = shared_from_this()](boost::system::error_code wait_ec) {
    if (wait_ec || !self->acceptor_.is_open()) return;
    self->do_accept();
  });
}

}  // namespace semvtr::server::detail
