// The Beast side of the test clients (the only test TU with Beast).

#include <poll.h>
#include <sys/socket.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "support.hpp"

namespace semvtr::test {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace bhttp = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

namespace {

// Blocking socket operations give up after `timeout` instead of hanging a test.
void set_timeouts(tcp::socket& s, std::chrono::milliseconds timeout) {
  timeval tv{static_cast<time_t>(timeout.count() / 1000), static_cast<suseconds_t>((timeout.count() % 1000) * 1000)};
  setsockopt(s.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(s.native_handle(), SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}

tcp::endpoint loopback(std::uint16_t port) { return {net::ip::make_address("127.0.0.1"), port}; }

}  // namespace

HttpResult http(std::uint16_t port, const std::string& method, const std::string& target,
                const std::string& authorization, const std::string& body, Headers headers) {
  net::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect(loopback(port));
  set_timeouts(socket, std::chrono::milliseconds(10000));
  bhttp::request<bhttp::string_body> req(bhttp::string_to_verb(method), target, 11);
  req.set(bhttp::field::host, "127.0.0.1:" + std::to_string(port));
  if (!authorization.empty()) req.set(bhttp::field::authorization, authorization);
  if (!body.empty()) req.set(bhttp::field::content_type, "application/json");
  for (auto& [k, v] : headers) req.set(k, v);
  req.body() = body;
  req.prepare_payload();
  bhttp::write(socket, req);
  beast::flat_buffer buffer;
  bhttp::response_parser<bhttp::string_body> parser;
  parser.body_limit(64u << 20);
  bhttp::read(socket, buffer, parser);
  const auto& res = parser.get();
  HttpResult out;
  out.status = res.result_int();
  for (const auto& f : res) {
    std::string name(f.name_string());
    std::transform(name.begin(), name.end(), name.begin(), ::tolower);
    out.headers[name] = std::string(f.value());
  }
  out.body = res.body();
  beast::error_code ec;
  socket.shutdown(tcp::socket::shutdown_both, ec);
  return out;
}

std::string raw_exchange(std::uint16_t port, const std::string& bytes, std::chrono::milliseconds timeout) {
  net::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect(loopback(port));
  set_timeouts(socket, timeout);
  beast::error_code ec;
  net::write(socket, net::buffer(bytes), ec);  // may fail half-way when the server refuses early
  // Plain poll/recv: Asio's blocking reads would wait forever past SO_RCVTIMEO.
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::string out;
  char chunk[4096];
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{socket.native_handle(), POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) break;
    const ssize_t n = ::recv(socket.native_handle(), chunk, sizeof chunk, 0);
    if (n <= 0) break;
    out.append(chunk, static_cast<std::size_t>(n));
  }
  return out;
}

struct WsClient::Impl {
  net::io_context ioc;
  websocket::stream<tcp::socket> ws{ioc};
  beast::flat_buffer buffer;
  std::deque<std::string> outbox;
  std::thread thread;
  WsClient* owner = nullptr;

  void do_read() {
    ws.async_read(buffer, [this](beast::error_code ec, std::size_t) {
      if (ec) {
        owner->closed_ = true;
        owner->cv_.notify_all();
        return;
      }
      {
        std::lock_guard lock(owner->mutex_);
        owner->messages_.push_back(beast::buffers_to_string(buffer.data()));
      }
      ++owner->received_;
      buffer.consume(buffer.size());
      owner->cv_.notify_all();
      do_read();
    });
  }
  void do_write() {
    ws.async_write(net::buffer(outbox.front()), [this](beast::error_code ec, std::size_t) {
      outbox.pop_front();
      if (!ec && !outbox.empty()) do_write();
    });
  }
};

WsClient::WsClient(std::uint16_t port, Headers headers, bool reading) : impl_(std::make_unique<Impl>()) {
  impl_->owner = this;
  auto& sock = impl_->ws.next_layer();
  sock.open(tcp::v4());
  if (!reading) {
    sock.set_option(net::socket_base::receive_buffer_size(4096));
  }
  sock.connect(loopback(port));
  set_timeouts(sock, std::chrono::milliseconds(5000));
  impl_->ws.set_option(websocket::stream_base::decorator([headers](websocket::request_type& req) {
    for (auto& [k, v] : headers) req.set(k, v);
  }));
  websocket::response_type res;
  beast::error_code ec;
  impl_->ws.handshake(res, "127.0.0.1:" + std::to_string(port), "/api/stream", ec);
  if (ec) {
    refused_status_ = res.result_int();
    return;
  }
  connected_ = true;
  if (reading) impl_->do_read();
  impl_->thread = std::thread([this] { impl_->ioc.run(); });
}

WsClient::~WsClient() {
  if (connected_) {
    net::post(impl_->ioc, [this] {
      beast::error_code ec;
      impl_->ws.next_layer().close(ec);
    });
  }
  if (impl_->thread.joinable()) {
    impl_->ioc.stop();
    impl_->thread.join();
  }
}

std::optional<nlohmann::json> WsClient::read(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  if (!cv_.wait_for(lock, timeout, [&] { return !messages_.empty() || closed_; }) || messages_.empty())
    return std::nullopt;
  const std::string text = std::move(messages_.front());
  messages_.pop_front();
  return nlohmann::json::parse(text, nullptr, false);
}

std::optional<nlohmann::json> WsClient::read_type(const std::string& type, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    auto m = read(left);
    if (!m) return std::nullopt;
    if (m->is_object() && m->value("type", "") == type) return m;
  }
  return std::nullopt;
}

void WsClient::send(const std::string& text) {
  net::post(impl_->ioc, [this, text] {
    impl_->outbox.push_back(text);
    if (impl_->outbox.size() == 1) impl_->do_write();
  });
}

}  // namespace semvtr::test
