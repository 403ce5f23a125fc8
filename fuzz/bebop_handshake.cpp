// The TCP handshake's JSON (handshake.hpp), read as the drone reads a request and as the
// controller reads a reply: only BebopError escapes, ports are in 1..65535 and are what the text
// says, and what was decoded encodes and decodes to the same values.

#include <nlohmann/json.hpp>

#include "fuzz_support.hpp"
#include "semvtr/drone/bebop/handshake.hpp"

namespace {

using namespace semvtr::bebop;
using nlohmann::json;

bool is_port(int p) { return p >= 1 && p <= 65535; }
bool is_port(const std::optional<int>& p) { return !p || is_port(*p); }

void check_request(std::string_view text) {
  HandshakeRequest r;
  try {
    r = decode_request(text);
  } catch (const BebopError&) {
    return;
  }
  FUZZ_CHECK(is_port(r.d2c_port) && is_port(r.video_stream_port) && is_port(r.video_control_port));
  const HandshakeRequest again = decode_request(encode_request(r));
  FUZZ_CHECK(again.d2c_port == r.d2c_port && again.controller_type == r.controller_type &&
             again.controller_name == r.controller_name && again.video_stream_port == r.video_stream_port &&
             again.video_control_port == r.video_control_port);
}

// The integer the text has at `key`, when it has one there.
std::optional<std::int64_t> integer_at(std::string_view text, const char* key) {
  const json j = json::parse(text.substr(0, text.find('\0')), nullptr, false);
  if (!j.is_object() || !j.contains(key) || !j[key].is_number_integer()) return std::nullopt;
  return j[key].get<std::int64_t>();
}

void check_reply(std::string_view text) {
  HandshakeReply r;
  try {
    r = decode_reply(text);
  } catch (const BebopError&) {
    return;
  }
  FUZZ_CHECK(integer_at(text, "status") == r.status);
  if (r.status != 0) return;
  FUZZ_CHECK(is_port(r.c2d_port) && is_port(r.video_server_stream_port) && is_port(r.video_server_control_port));
  if (const auto port = integer_at(text, "c2d_port")) FUZZ_CHECK(*port == r.c2d_port);
  const HandshakeReply again = decode_reply(encode_reply(r));
  FUZZ_CHECK(again.status == r.status && again.c2d_port == r.c2d_port &&
             again.video_server_stream_port == r.video_server_stream_port &&
             again.video_server_control_port == r.video_server_control_port);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  check_request(text);
  check_reply(text);
  return 0;
}
