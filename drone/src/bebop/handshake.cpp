#include "semvtr/drone/bebop/handshake.hpp"

#include <charconv>
#include <cstdint>
#include <limits>

#include <nlohmann/json.hpp>

namespace semvtr::bebop {
namespace {

using nlohmann::json;

json parse_object(std::string_view text, const char* what) {
  const auto nul = text.find('\0');
  if (nul != text.npos) text = text.substr(0, nul);
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw BebopError(std::string("handshake ") + what + " is not a JSON object: '" + std::string(text.substr(0, 200)) +
                     "'");
  return j;
}

// An integer that fits an int; a larger one is not read as another, truncated, number.
std::optional<int> optional_int(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number_integer()) return std::nullopt;
  using limits = std::numeric_limits<int>;
  if (it->is_number_unsigned())
    return it->get<std::uint64_t>() <= static_cast<std::uint64_t>(limits::max()) ? std::optional(it->get<int>())
                                                                                 : std::nullopt;
  const auto v = it->get<std::int64_t>();
  return v >= limits::min() && v <= limits::max() ? std::optional(static_cast<int>(v)) : std::nullopt;
}

// node-bebop sends its ports as strings of digits; accept those too.
std::optional<int> port_text(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_string()) return std::nullopt;
  const std::string& text = it->get_ref<const std::string&>();
  int v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

int port_in(const json& j, const char* key, const char* what) {
  auto v = optional_int(j, key);
  if (!v) v = port_text(j, key);
  if (!v) throw BebopError(std::string("handshake ") + what + " has no integer '" + key + "'");
  if (*v < 1 || *v > 65535)
    throw BebopError(std::string("handshake ") + what + " has '" + key + "' " + std::to_string(*v) +
                     " outside 1..65535");
  return *v;
}

std::optional<int> optional_port(const json& j, const char* key, const char* what) {
  if (!j.contains(key)) return std::nullopt;
  return port_in(j, key, what);
}

// A name is informational: anything but a string reads as empty.
std::string name_in(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : "";
}

}  // namespace

std::string encode_request(const HandshakeRequest& r) {
  json j{{"d2c_port", r.d2c_port},
         {"controller_type", r.controller_type},
         {"controller_name", r.controller_name},
         {"qos_mode", r.qos_mode}};
  if (r.video_stream_port && r.video_control_port) {
    j["arstream2_client_stream_port"] = *r.video_stream_port;
    j["arstream2_client_control_port"] = *r.video_control_port;
    j["arstream2_supported_metadata_version"] = 1;
  }
  return j.dump();
}

HandshakeRequest decode_request(std::string_view text) {
  const json j = parse_object(text, "request");
  HandshakeRequest r;
  r.d2c_port = port_in(j, "d2c_port", "request");
  r.controller_type = name_in(j, "controller_type");
  r.controller_name = name_in(j, "controller_name");
  r.qos_mode = optional_int(j, "qos_mode").value_or(0);  // pyparrot and node-bebop send none
  if (j.contains("arstream2_client_stream_port") && j.contains("arstream2_client_control_port")) {
    r.video_stream_port = port_in(j, "arstream2_client_stream_port", "request");
    r.video_control_port = port_in(j, "arstream2_client_control_port", "request");
  }
  return r;
}

std::string encode_reply(const HandshakeReply& r) {
  json j{{"status", r.status}};
  if (r.status == 0) {
    j["c2d_port"] = r.c2d_port;
    j["c2d_update_port"] = 51;
    j["c2d_user_port"] = 21;
    j["qos_mode"] = r.qos_mode;
    if (r.video_server_stream_port) j["arstream2_server_stream_port"] = *r.video_server_stream_port;
    if (r.video_server_control_port) j["arstream2_server_control_port"] = *r.video_server_control_port;
  }
  std::string out = j.dump();
  out.push_back('\0');
  return out;
}

HandshakeReply decode_reply(std::string_view text) {
  const json j = parse_object(text, "reply");
  HandshakeReply r;
  const auto status = optional_int(j, "status");
  if (!status) throw BebopError("handshake reply has no integer 'status': " + j.dump());
  r.status = *status;
  if (r.status != 0) return r;
  r.c2d_port = port_in(j, "c2d_port", "reply");
  r.video_server_stream_port = optional_port(j, "arstream2_server_stream_port", "reply");
  r.video_server_control_port = optional_port(j, "arstream2_server_control_port", "reply");
  r.qos_mode = optional_int(j, "qos_mode").value_or(0);
  return r;
}

std::string describe_status(int status) {
  const std::string code = " (" + std::to_string(status) + ")";
  switch (status) {
    case 0:
      return "accepted";
    case -3999:
      return "another controller is connected to the drone" + code;
    case -3998:
      return "the drone is not ready" + code;
    case -3997:
      return "the drone has another device id" + code;
    default:
      return "refused with libARDiscovery error" + code;
  }
}

}  // namespace semvtr::bebop
