// MJPEG sessions: after the multipart header, each new video frame from the hub, latest-wins,
// at most `max_fps`; a write stuck past the stall timeout closes the connection.

#include <iostream>

#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>

#include "detail/guard.hpp"
#include "detail/sessions.hpp"

namespace semvtr::server::detail {

namespace {

namespace net = boost::asio;
using Clock = std::chrono::steady_clock;

const std::string kHeader =
    "HTTP/1.1 200 OK\r\nServer: semvtr\r\n"
    "Content-Type: multipart/x-mixed-replace; boundary=semvtrframe\r\n"
    "Cache-Control: no-cache, no-store, must-revalidate\r\nPragma: no-cache\r\nConnection: close\r\n\r\n";

class mjpeg_session : public Subscriber, public std::enable_shared_from_this<mjpeg_session> {
 public:
  mjpeg_session(beast::tcp_stream&& stream, std::shared_ptr<ServerContext> context,
                std::unique_ptr<ConnectionSlot> slot, double max_fps)
      : stream_(std::move(stream)),
        context_(std::move(context)),
        slot_(std::move(slot)),
        min_interval_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(0.999 / max_fps))) {}

  ~mjpeg_session() override { context_->hub.leave(this); }

  void run() {
    stream_.expires_after(context_->config.stall_timeout);
    net::async_write(stream_, net::buffer(kHeader), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->fail(ec);
      self->context_->hub.join(self);
      self->do_read();
    });
  }

  bool wants(Channel channel) const override { return channel == Channel::video; }

  void deliver(Channel, Message frame) override {
    net::post(stream_.get_executor(), [self = shared_from_this(), frame = std::move(frame)]() mutable {
      if (guarded("mjpeg frame", [&] { self->on_frame(std::move(frame)); })) self->end();
    });
  }

  void close() override {
    net::post(stream_.get_executor(), [self = shared_from_this()] { self->end(); });
  }

  std::size_t queued_bytes() const override { return queued_.load(); }

 private:
  // The pending read keeps the session alive between frames and sees the client leave. On the
  // raw socket, so that the write timeout of the tcp_stream does not apply to it.
  void do_read() {
    stream_.socket().async_read_some(net::buffer(scratch_),
                                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                                       if (!ec) return self->do_read();
                                       self->done_ = true;
                                       beast::error_code ignored;
                                       self->stream_.socket().close(ignored);
                                     });
  }

  void end() {
    done_ = true;
    beast::error_code ec;
    stream_.socket().shutdown(net::ip::tcp::socket::shutdown_both, ec);
  }

  void on_frame(Message frame) {
    if (done_) return;
    pending_ = std::move(frame);
    queued_ = pending_->size();
    if (!in_flight_) do_write();
  }

  void do_write() {
    if (!pending_ || Clock::now() - last_sent_ < min_interval_) return;  // too soon: skip
    in_flight_ = std::move(pending_);
    queued_ = 0;
    last_sent_ = Clock::now();
    stream_.expires_after(context_->config.stall_timeout);
    net::async_write(stream_, net::buffer(*in_flight_), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->in_flight_.reset();
      if (ec) return self->fail(ec);
      self->do_write();
    });
  }

  void fail(beast::error_code ec) {
    done_ = true;
    if (ec == beast::error::timeout) std::cerr << "semvtr serve: closing an MJPEG client that stopped reading\n";
  }

  beast::tcp_stream stream_;
  std::shared_ptr<ServerContext> context_;
  std::unique_ptr<ConnectionSlot> slot_;
  Clock::duration min_interval_;
  Message pending_, in_flight_;
  Clock::time_point last_sent_{};
  std::array<char, 512> scratch_{};
  bool done_ = false;
  std::atomic<std::size_t> queued_{0};
};

}  // namespace

void start_mjpeg_session(beast::tcp_stream&& stream, std::shared_ptr<ServerContext> context,
                         std::unique_ptr<ConnectionSlot> slot, double max_fps) {
  set_stream_buffer(stream, context->config);
  std::make_shared<mjpeg_session>(std::move(stream), std::move(context), std::move(slot), max_fps)->run();
}

}  // namespace semvtr::server::detail
