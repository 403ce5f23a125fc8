#include "bebop/detail/video_receiver.hpp"

#include <algorithm>
#include <array>
#include <optional>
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
  RtpReorderBuffer reorder;
  OnPicture on_picture;
  std::thread thread;
  asio::steady_timer report_timer{io};
  std::optional<udp::endpoint> report_target;
  // Reception statistics for the receiver reports (RFC 3550 appendix A.3).
  std::optional<std::uint32_t> source_ssrc;
  std::uint16_t max_seq = 0;
  std::uint32_t cycles = 0, base_seq = 0, received = 0, expected_prior = 0, received_prior = 0;

  void count(const RtpPacket& p) {
    if (!source_ssrc) {
      source_ssrc = p.ssrc;
      base_seq = max_seq = p.seq;
    } else if (static_cast<std::int16_t>(p.seq - max_seq) > 0) {
      if (p.seq < max_seq) cycles += 1u << 16;
      max_seq = p.seq;
    }
    ++received;
  }
  void do_report() {
    report_timer.expires_after(std::chrono::seconds(1));
    report_timer.async_wait([this](boost::system::error_code ec) {
      if (ec) return;
      send_report();
      do_report();
    });
  }
  void send_report() {
    if (!source_ssrc || !report_target) return;
    const std::uint32_t extended = cycles + max_seq;
    const std::uint32_t expected = extended - base_seq + 1;
    const std::uint32_t expected_interval = expected - expected_prior;
    const std::uint32_t received_interval = received - received_prior;
    expected_prior = expected;
    received_prior = received;
    ReceptionReport r;
    r.source_ssrc = *source_ssrc;
    r.extended_highest_seq = extended;
    r.cumulative_lost = static_cast<std::int32_t>(expected - received);
    if (expected_interval > received_interval)
      r.fraction_lost = static_cast<std::uint8_t>(
          std::min<std::uint32_t>(255, ((expected_interval - received_interval) << 8) / expected_interval));
    boost::system::error_code ignored;
    rtcp.send_to(asio::buffer(rtcp_receiver_report(kReceiverSsrc, r)), *report_target, 0, ignored);
  }
  static constexpr std::uint32_t kReceiverSsrc = 0x53454D56;  // "SEMV"

  void bind(const asio::ip::address& local, int port);
  // The decoder's references are the last session's pictures: a P picture would be drawn on them.
  void restart(const udp::endpoint& target) {
    report_target = target;
    decoder.restart();
    depacketizer = H264Depacketizer();
    reorder = RtpReorderBuffer();
    source_ssrc.reset();
    cycles = base_seq = received = expected_prior = received_prior = 0;
  }
  void do_receive() {
    rtp.async_receive_from(asio::buffer(rx), sender, [this](boost::system::error_code ec, std::size_t n) {
      if (ec == asio::error::operation_aborted) return;
      if (!ec) on_datagram(n);
      do_receive();
    });
  }
  void on_datagram(std::size_t n) {
    const auto first = parse_rtp(std::span(rx.data(), n));
    if (!first || first->payload_type != kRtpPayloadType) return;
    count(*first);
    for (const Bytes& datagram : reorder.push(first->seq, Bytes(rx.data(), rx.data() + n))) {
      const auto packet = parse_rtp(datagram);
      auto unit = depacketizer.push(*packet);
      if (!unit) continue;
      if (auto picture = decoder.decode(*unit, depacketizer.damaged()))
        on_picture(std::move(*picture), static_cast<double>(packet->timestamp) / kRtpClockHz);
    }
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
      throw BebopError("cannot listen for video on UDP ports " + std::to_string(port) + "/" + std::to_string(port + 1) +
                       ": " + ec.message());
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

void VideoReceiver::begin_stream(const asio::ip::address& drone, int control_port) {
  // On the receiver's own thread (a reconnection comes while pictures arrive); before start()
  // it waits in the queue.
  asio::post(impl_->io, [this, target = udp::endpoint(drone, static_cast<unsigned short>(control_port))] {
    impl_->restart(target);
  });
}

void VideoReceiver::start() {
  if (impl_->thread.joinable()) return;
  impl_->do_receive();
  impl_->do_report();
  impl_->thread = std::thread([this] { impl_->io.run(); });
}

void VideoReceiver::stop() {
  if (!impl_->thread.joinable()) return;
  asio::post(impl_->io, [this] {
    boost::system::error_code ignored;
    impl_->rtp.close(ignored);
    impl_->rtcp.close(ignored);
    impl_->report_timer.cancel();
    impl_->io.stop();
  });
  impl_->thread.join();
}

}  // namespace semvtr::bebop::detail
