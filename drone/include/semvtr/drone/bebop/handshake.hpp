#pragma once
// The connection handshake on TCP 44444 (fact sheet §2): the controller sends one JSON object,
// the drone answers one JSON object (followed by a NUL), then the connection closes.

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace semvtr::bebop {

inline constexpr int kDefaultDiscoveryPort = 44444;

// Thrown for anything that stops a connection: unreachable drone, refusal, bad reply.
struct BebopError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct HandshakeRequest {
  int d2c_port = 43210;  // where the controller listens for the drone's frames
  std::string controller_type = "computer";
  std::string controller_name = "semvtr";
  std::optional<int> video_stream_port;   // RTP; with video_control_port announces ARStream2
  std::optional<int> video_control_port;  // RTCP
  // libARDiscovery asks for 1 (requested_qos_level = 1): the drone then marks its datagrams
  // with IP precedence, and so do we once its reply echoes 1.
  int qos_mode = 1;
};

struct HandshakeReply {
  int status = 0;    // 0 accepted; otherwise a libARDiscovery error code
  int c2d_port = 0;  // where the drone listens for the controller's frames
  std::optional<int> video_server_stream_port, video_server_control_port;
  int qos_mode = 0;  // 1: mark our datagrams with DSCP CS6 as libARDiscovery does
};

std::string encode_request(const HandshakeRequest& request);
// Throws BebopError when the text is not a JSON object with an integer d2c_port.
HandshakeRequest decode_request(std::string_view text);
// The JSON text followed by one NUL, as the drone sends it.
std::string encode_reply(const HandshakeReply& reply);
// Reads up to the first NUL (or the end). Throws BebopError for anything but a JSON object with
// an integer status (and, when status is 0, an integer c2d_port in 1..65535).
HandshakeReply decode_reply(std::string_view text);
// What a status means, for messages: "accepted", "another controller is connected (-3999)", ...
std::string describe_status(int status);

}  // namespace semvtr::bebop
