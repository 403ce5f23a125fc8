// WebSocket sessions: the live JSON streams out, stick/stop/emergency/ping in. One write in
// flight; the queue keeps only the newest message per latest-wins channel, plus a byte-capped
// FIFO for logs and replies; a client whose write stays stuck past the stall timeout is closed.

#include <deque>
#include <iostream>

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include "detail/guard.hpp"
#include "detail/sessions.hpp"

namespace semvtr::server::detail {

namespace {

namespace net = boost::asio;
namespace websocket = beast::websocket;
using Clock = std::chrono::steady_clock;

class websocket_session : public Subscriber, public std::enable_shared_from_this<websocket_session> {
 public:
  websocket_session(beast::tcp_stream&& stream, std::shared_ptr<ServerContext> context,
                    std::unique_ptr<ConnectionSlot> slot, Role role)
      : ws_(std::move(stream)),
        context_(std::move(context)),
        slot_(std::move(slot)),
        role_(role),
        watchdog_(ws_.get_executor()) {}

  ~websocket_session() override { context_->hub.leave(this); }

  void run(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "semvtr"); }));
    ws_.read_message_max(context_->config.max_client_message_bytes);
    ws_.async_accept(request, beast::bind_front_handler(&websocket_session::on_accept, shared_from_this()));
  }

  bool wants(Channel channel) const override { return channel != Channel::video && channel != Channel::reply; }

  void deliver(Channel channel, Message message) override {
    net::post(ws_.get_executor(), [self = shared_from_this(), channel, message = std::move(message)]() mutable {
      self->enqueue(channel, std::move(message));
    });
  }

  void close() override {
    net::post(ws_.get_executor(), [self = shared_from_this()] {
      self->closing_ = true;
      if (!self->in_flight_ && !self->done_) self->do_close();
    });
  }

  std::size_t queued_bytes() const override { return queued_.load(); }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) return fail(ec, "accept");
    std::string hello;
    if (guarded("websocket hello", [&] { hello = context_->api.hello(role_); })) return do_close();
    enqueue(Channel::reply, std::make_shared<const std::string>(std::move(hello)));
    context_->hub.join(shared_from_this());
    do_read();
    do_watch();
  }

  void do_read() {
    ws_.async_read(buffer_, beast::bind_front_handler(&websocket_session::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec) {
      done_ = true;
      watchdog_.cancel();
      return fail(ec, "read");
    }
    const std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    std::optional<std::string> reply;
    // A failing command is this client's error, not the end of its session or the server.
    if (const auto error = guarded("websocket message", [&] { reply = context_->api.on_stream_message(role_, text); }))
      reply = stream_error("internal", "the server failed to handle the message: " + *error);
    if (reply) enqueue(Channel::reply, std::make_shared<const std::string>(std::move(*reply)));
    do_read();
  }

  void enqueue(Channel channel, Message message) {
    if (closing_ || done_) return;
    std::size_t bytes = queued_bytes_;
    if (is_latest_wins(channel)) {
      auto& slot = latest_[static_cast<int>(channel)];
      if (slot) bytes -= slot->size();
      bytes += message->size();
      slot = std::move(message);
    } else {
      bytes += message->size();
      fifo_bytes_ += message->size();
      fifo_.push_back(std::move(message));
      while (fifo_bytes_ > context_->config.log_queue_bytes && fifo_.size() > 1) {
        fifo_bytes_ -= fifo_.front()->size();
        bytes -= fifo_.front()->size();
        fifo_.pop_front();  // the oldest log lines go first
      }
    }
    queued_bytes_ = bytes;
    queued_ = bytes;
    if (!in_flight_) do_write();
  }

  // Next message: logs and replies in order, then the latest-wins channels round-robin.
  Message take_next() {
    Message next;
    if (!fifo_.empty()) {
      next = std::move(fifo_.front());
      fifo_.pop_front();
      fifo_bytes_ -= next->size();
    } else {
      for (int i = 0; i < kChannelCount && !next; ++i) {
        const int c = (next_channel_ + i) % kChannelCount;
        if (latest_[c]) {
          next = std::move(latest_[c]);
          next_channel_ = c + 1;
        }
      }
    }
    if (next) queued_bytes_ -= next->size();
    queued_ = queued_bytes_;
    return next;
  }

  void do_write() {
    in_flight_ = take_next();
    if (!in_flight_) {
      if (closing_) do_close();
      return;
    }
    write_started_ = Clock::now();
    ws_.text(true);
    ws_.async_write(net::buffer(*in_flight_),
                    beast::bind_front_handler(&websocket_session::on_write, shared_from_this()));
  }

  void on_write(beast::error_code ec, std::size_t) {
    in_flight_.reset();
    if (ec) {
      done_ = true;
      return fail(ec, "write");
    }
    if (closing_) return do_close();
    do_write();
  }

  void do_close() {
    if (done_) return;
    done_ = true;
    ws_.async_close(websocket::close_code::going_away, [self = shared_from_this()](beast::error_code) {});
  }

  // Once a second: a write stuck longer than the stall timeout closes the connection.
  void do_watch() {
    watchdog_.expires_after(std::chrono::seconds(1));
    watchdog_.async_wait([self = shared_from_this()](beast::error_code ec) { self->on_watch(ec); });
  }

  void on_watch(beast::error_code ec) {
    if (ec || done_) return;
    if (in_flight_ && Clock::now() - write_started_ > context_->config.stall_timeout) {
      std::cerr << "semvtr serve: closing a WebSocket client that stopped reading\n";
      done_ = true;
      beast::get_lowest_layer(ws_).close();
      return;
    }
    do_watch();
  }

  void fail(beast::error_code ec, const char* what) {
    if (ec == net::error::operation_aborted || ec == websocket::error::closed || ec == net::error::eof ||
        ec == net::error::connection_reset || ec == net::error::broken_pipe || ec == beast::error::timeout)
      return;
    std::cerr << "semvtr serve: websocket " << what << ": " << ec.message() << "\n";
  }

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  std::shared_ptr<ServerContext> context_;
  std::unique_ptr<ConnectionSlot> slot_;
  Role role_;
  net::steady_timer watchdog_;
  // Touched only on the strand:
  std::array<Message, kChannelCount> latest_;
  std::deque<Message> fifo_;
  std::size_t fifo_bytes_ = 0, queued_bytes_ = 0;
  Message in_flight_;
  Clock::time_point write_started_;
  int next_channel_ = 0;
  bool closing_ = false, done_ = false;
  std::atomic<std::size_t> queued_{0};  // read from other threads
};

}  // namespace

void start_websocket_session(beast::tcp_stream&& stream, http::request<http::string_body> request,
                             std::shared_ptr<ServerContext> context, std::unique_ptr<ConnectionSlot> slot, Role role) {
  set_stream_buffer(stream, context->config);
  std::make_shared<websocket_session>(std::move(stream), std::move(context), std::move(slot), role)
      ->run(std::move(request));
}

}  // namespace semvtr::server::detail
