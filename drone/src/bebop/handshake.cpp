#include "semvtr/drone/bebop/handshake.hpp"

#include <nlohmann/json.hpp>

namespace semvtr::bebop {
namespace {

using nlohmann::json;

json parse_object(std::string_view text, const char* what) {
  const auto nul = text.find('\0');
  if (nul != text.npos) text = text.substr(0, nul);
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw BebopError(std::string("handshake ") + what + " is not a JSON object: '" +
                     std::string(text.substr(0, 200)) + "'");
  return j;
}

std::optional<int> optional_int(const json& j, const char* key) {
  if (auto it = j.find(key); it != j.end() && it->is_number_integer()) return it->get<int>();
  return std::nullopt;
}

int port_in(const json& j, const char* key, const char* what) {
  const auto v = optional_int(j, key);
  // node-bebop sends its ports as strings; accept those too.
  if (!v) {
    if (auto it = j.find(key); it != j.end() && it->is_string()) {
      try {
        return std::stoi(it->get<std::string>());
      } catch (const std::exception&) {
      }
    }
    throw BebopError(std::string("handshake ") + what + " has no integer '" + key + "'");
  }
  if (*v < 1 || *v > 65535)
    throw BebopError(std::string("handshake ") + what + " has '" + key + "' " +
                     std::to_string(*v) + " outside 1..65535");
  return *v;
}

}  // namespace

std::string encode_request(const HandshakeRequest& r) {
  json j{{"d2c_port", r.d2c_port},
         {"controller_type", r.controller_type},
         {"controller_name", r.controller_name}};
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
  r.controller_type = j.value("controller_type", "");
  r.controller_name = j.value("controller_name", "");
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
    j["qos_mode"] = 0;
    if (r.video_server_stream_port) j["arstream2_server_stream_port"] = *r.video_server_stream_port;
    if (r.video_server_control_port)
      j["arstream2_server_control_port"] = *r.video_server_control_port;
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
  r.video_server_stream_port = optional_int(j, "arstream2_server_stream_port");
  r.video_server_control_port = optional_int(j, "arstream2_server_control_port");
  return r;
}

std::string describe_status(int status) {
  const std::string code = " (" + std::to_string(status) + ")";
  switch (status) {
    case 0: return "accepted";
    case -3999: return "another controller is connected to the drone" + code;
    case -3998: return "the drone is not ready" + code;
    case -3997: return "the drone has another device id" + code;
    default: return "refused with libARDiscovery error" + code;
  }
}

}  // namespace semvtr::bebop
