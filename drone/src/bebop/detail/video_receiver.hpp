#pragma once
// Receives the Bebop's RTP/H.264 stream on the client ports and decodes it on its own thread, so
// that decoding never delays the PCMD loop. Each decoded picture goes to the callback. Packets
// are put back in order, and a receiver report goes to the drone every second, as
// libARStream2's receiver does.

#include <functional>
#include <memory>

#include <boost/asio/ip/address.hpp>
#include <opencv2/core/mat.hpp>

namespace semvtr::bebop::detail {

class VideoReceiver {
 public:
  using OnPicture = std::function<void(cv::Mat bgr, double timestamp_s)>;
  // Binds RTP on `port` and RTCP on port + 1 at `local` (port 0: a free pair). Throws BebopError.
  VideoReceiver(const boost::asio::ip::address& local, int port, OnPicture on_picture);
  ~VideoReceiver();
  int rtp_port() const;
  // A new session with the drone: our RTCP receiver reports go to its control port from now on
  // (none until then), and the stream starts afresh: the pictures of an earlier session are
  // forgotten, the first one shown comes from the next IDR or the end of the next refresh.
  void begin_stream(const boost::asio::ip::address& drone, int control_port);
  void start();
  void stop();  // idempotent

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semvtr::bebop::detail
