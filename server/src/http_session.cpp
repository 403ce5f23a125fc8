// HTTP/1.1 sessions: read a request and send the Api's answer, or hand the connection to the
// WebSocket or MJPEG session the Api names.

#include <iostream>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

#include "detail/guard.hpp"
#include "detail/listener.hpp"
#include "detail/sessions.hpp"

namespace semvtr::server::detail {

namespace {

namespace net = boost::asio;
using tcp = net::ip::tcp;

HttpRequest to_api_request(const http::request<http::string_body>& req) {
  HttpRequest r;
  r.method = std::string(req.method_string());
  r.target = std::string(req.target());
  r.authorization = std::string(req[http::field::authorization]);
  r.cookie = std::string(req[http::field::cookie]);
  r.content_type = std::string(req[http::field::content_type]);
  r.origin = std::string(req[http::field::origin]);
  r.host = std::string(req[http::field::host]);
  r.body = req.body();
  r.upgrade = beast::websocket::is_upgrade(req);
  return r;
}

class http_session : public std::enable_shared_from_this<http_session> {
 public:
  http_session(tcp::socket&& socket, std::shared_ptr<ServerContext> context, std::unique_ptr<ConnectionSlot> slot)
      : stream_(std::move(socket)), context_(std::move(context)), slot_(std::move(slot)) {}

  void run() {
    slot_->on_evict([weak = weak_from_this()] {
      if (auto self = weak.lock()) net::post(self->stream_.get_executor(), [self] { self->evicted(); });
    });
    net::dispatch(stream_.get_executor(), beast::bind_front_handler(&http_session::do_read, shared_from_this()));
  }

 private:
  // Strangers get the shorter deadline: their connection is only ever good for one request.
  std::chrono::milliseconds read_timeout() const {
    const auto& c = context_->config;
    return slot_->authenticated() ? c.request_timeout : std::min(c.request_timeout, c.first_request_timeout);
  }

  void do_read() {
    parser_.emplace();
    parser_->body_limit(context_->config.max_body_bytes);
    parser_->header_limit(static_cast<std::uint32_t>(context_->config.max_header_bytes));
    stream_.expires_after(read_timeout());
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&http_session::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream) return do_close();
    if (ec == http::error::body_limit)
      return send(
          error_response(413, "payload_too_large",
                         "the request body is over " + std::to_string(context_->config.max_body_bytes) + " bytes"),
          true);
    if (ec == http::error::header_limit)
      return send(error_response(431, "bad_request", "the request headers are too large"), true);
    if (ec == beast::error::timeout || ec == net::error::operation_aborted) return;
    if (ec.category() == http::make_error_code(http::error::bad_target).category())
      return send(error_response(400, "bad_request", "malformed HTTP request: " + ec.message()), true);
    if (ec) return fail(ec, "read");

    http::request<http::string_body> req = parser_->release();
    const auto target = req.target();
    const std::string where =
        "http " + std::string(req.method_string()) + " " + std::string(target.substr(0, target.find('?')));
    if (const auto error = guarded(where, [&] { handle(req); }); error && !handed_over_)
      send(error_response(500, "internal", "the server failed to answer: " + *error), true);
  }

  void handle(http::request<http::string_body>& req) {
    const HttpRequest request = to_api_request(req);
    if (!authenticate(request))
      return send(error_response(503, "unavailable",
                                 "too many connections: at most " + std::to_string(context_->config.max_connections) +
                                     " authenticated at once"),
                  true);
    // A stranger's connection ends with its answer: it holds no slot while idle.
    const bool close = !req.keep_alive() || !slot_->authenticated();
    ApiAnswer answer = context_->api.handle(request);
    if (answer.handover) return hand_over(req, *answer.handover);
    if (req.method() == http::verb::head) answer.body.clear();
    const bool close_after = close || answer.close;
    send(std::move(answer), close_after, req.version());
  }

  // A request with a valid token moves a stranger's connection to the authenticated pool; false
  // when that is full.
  bool authenticate(const HttpRequest& request) {
    if (slot_->authenticated() || context_->api.presented_role(request) == Role::none) return true;
    return slot_->authenticate();
  }

  void hand_over(http::request<http::string_body>& req, const StreamHandover& to) {
    handed_over_ = true;
    if (to.session == StreamHandover::Session::mjpeg)
      return start_mjpeg_session(std::move(stream_), context_, std::move(slot_), to.max_fps);
    stream_.expires_never();
    start_websocket_session(std::move(stream_), std::move(req), context_, std::move(slot_), to.role);
  }

  void send(HttpResponse r, bool close, unsigned version = 11) {
    auto res = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(r.status), version);
    res->set(http::field::server, "semvtr");
    res->set(http::field::content_type, r.content_type);
    for (auto& [name, value] : r.headers) res->set(name, value);
    res->body() = std::move(r.body);
    res->keep_alive(!close);
    res->prepare_payload();
    // Its own deadline: what is left of the read's would cut a large answer short.
    stream_.expires_after(context_->config.stall_timeout);
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
      self->on_write(ec, res->need_eof());
    });
  }

  void on_write(beast::error_code ec, bool close) {
    if (ec) return fail(ec, "write");
    if (close) return do_close();
    do_read();
  }

  // Half-closes, then reads and discards what the client still sends (the rest of a refused
  // body) for a moment, so that it sees our answer instead of a reset.
  void do_close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    drained_ = 0;
    do_drain();
  }

  void do_drain() {
    stream_.expires_after(std::chrono::seconds(2));
    stream_.async_read_some(net::buffer(scratch_), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      self->drained_ += n;
      if (!ec && self->drained_ < (8u << 20)) self->do_drain();
    });
  }

  // A newer stranger took this one's place in the pool: its pending operation ends aborted.
  void evicted() {
    if (handed_over_) return;
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
    stream_.close();
  }

  void fail(beast::error_code ec, const char* what) {
    if (ec == net::error::operation_aborted || ec == beast::error::timeout || ec == net::error::eof ||
        ec == net::error::connection_reset || ec == net::error::broken_pipe)
      return;
    std::cerr << "semvtr serve: http " << what << ": " << ec.message() << "\n";
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::shared_ptr<ServerContext> context_;
  std::unique_ptr<ConnectionSlot> slot_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::array<char, 16384> scratch_{};
  std::size_t drained_ = 0;
  bool handed_over_ = false;  // the stream and the slot belong to a WebSocket or MJPEG session
};

}  // namespace

void start_http_session(tcp::socket&& socket, std::shared_ptr<ServerContext> context,
                        std::unique_ptr<ConnectionSlot> slot) {
  std::make_shared<http_session>(std::move(socket), std::move(context), std::move(slot))->run();
}

}  // namespace semvtr::server::detail
