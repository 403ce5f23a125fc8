#include "bebop/detail/video_receiver.hpp"

#include <array>
#include <thread>

#include <boost/asio.hpp>

#include "bebop/detail/h264_codec.hpp"
#include "semvtr/drone/bebop/handshake.hpp"
#include "semvtr/drone/bebop/rtp.hpp"

namespace semvtr::bebop::detail {

namespace asio = boost::asio;
using asio::ip::udp;

struct VideoReceiver::Impl {
  asio::io_context io;
  udp::socket rtp{io}, rtcp{io};
  udp::endpoint sender;
  std::array<std::uint8_t, 65536> rx{};
  H264Depacketizer depacketizer;
  H264Decoder decoder;
  OnPicture on_picture;
  std::thread thread;

  void bind(const asio::ip::address& local, int port);
  void do_receive() {
    rtp.async_receive_from(asio::buffer(rx), sender, [this](boost::system::error_code ec, std::size_t n) {
      if (ec == asio::error::operation_aborted) return;
      if (!ec) on_datagram(n);
      do_receive();
    });
  }
  void on_datagram(std::size_t n) {
    const auto packet = parse_rtp(std::span(rx.data(), n));
    if (!packet || packet->payload_type != kRtpPayloadType) return;
    auto unit = depacketizer.push(*packet);
    if (!unit) return;
    if (auto picture = decoder.decode(*unit))
      on_picture(std::move(*picture), static_cast<double>(packet->timestamp) / kRtpClockHz);
  }
};

void VideoReceiver::Impl::bind(const asio::ip::address& local, int port) {
  const auto protocol = local.is_v4() ? udp::v4() : udp::v6();
  // With port 0 the RTP port is free but port + 1 may not be: try a few pairs.
  for (int attempt = 0; attempt < 20; ++attempt) {
    boost::system::error_code ec;
    rtp.open(protocol);
    rtp.bind(udp::endpoint(local, static_cast<unsigned short>(port)), ec);
    if (!ec) {
      const auto rtcp_port = static_cast<unsigned short>(rtp.local_endpoint().port() + 1);
      rtcp.open(protocol);
      rtcp.bind(udp::endpoint(local, rtcp_port), ec);
      if (!ec) return;
      rtcp.close();
    }
    rtp.close();
    if (port != 0)
      throw BebopError("cannot listen for video on UDP ports " + std::to_string(port) + "/" +
                       std::to_string(port + 1) + ": " + ec.message());
  }
  throw BebopError("cannot find two adjacent free UDP ports for video");
}

VideoReceiver::VideoReceiver(const asio::ip::address& local, int port, OnPicture on_picture)
    : impl_(std::make_unique<Impl>()) {
  impl_->on_picture = std::move(on_picture);
  impl_->bind(local, port);
  // Large enough for a key frame's burst of packets.
  impl_->rtp.set_option(asio::socket_base::receive_buffer_size(4 << 20));
}

VideoReceiver::~VideoReceiver() { stop(); }

int VideoReceiver::rtp_port() const { return impl_->rtp.local_endpoint().port(); }

void VideoReceiver::start() {
  if (impl_->thread.joinable()) return;
  impl_->do_receive();
  impl_->thread = std::thread([this] { impl_->io.run(); });
}

void VideoReceiver::stop() {
  if (!impl_->thread.joinable()) return;
  asio::post(impl_->io, [this] {
    boost::system::error_code ignored;
    impl_->rtp.close(ignored);
    impl_->rtcp.close(ignored);
  });
  impl_->thread.join();
}

}  // namespace semvtr::bebop::detail
