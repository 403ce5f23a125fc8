#pragma once
// The sessions an http_session upgrades into (Beast types: include only from session TUs).

#include <memory>

#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>

#include "detail/server_context.hpp"

namespace semvtr::server::detail {

namespace beast = boost::beast;
namespace http = beast::http;

// Applies the stream send-buffer size to a connection about to stream.
inline void set_stream_buffer(beast::tcp_stream& stream, const ServerConfig& config) {
  if (config.stream_send_buffer_bytes <= 0) return;
  boost::system::error_code ec;
  stream.socket().set_option(boost::asio::socket_base::send_buffer_size(config.stream_send_buffer_bytes), ec);
}

// Takes over an upgraded connection: the WebSocket stream (accepts `request`, then streams).
void start_websocket_session(beast::tcp_stream&& stream, http::request<http::string_body> request,
                             std::shared_ptr<ServerContext> context, std::unique_ptr<ConnectionSlot> slot, Role role);
// Takes over a GET /api/video.mjpg connection: multipart JPEG frames until the client goes.
void start_mjpeg_session(beast::tcp_stream&& stream, std::shared_ptr<ServerContext> context,
                         std::unique_ptr<ConnectionSlot> slot, double max_fps);

}  // namespace semvtr::server::detail
