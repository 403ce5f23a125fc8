// The HTTP API (server/src/detail/api.hpp) on requests as Beast would deliver them: the input is
// a request's text, "METHOD TARGET\n", "Name: value\n" lines, an empty line, then the body.
// Every answer is checked (api_fixture.hpp), and so is the WebSocket upgrade's authorization.
// A header "X-Fuzz-Flying: 1" has the vehicle report that it is flying.

#include <cctype>

#include "api_fixture.hpp"
#include "fuzz_support.hpp"

namespace {

using namespace semvtr;
using server::detail::HttpRequest;

bool is_token_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) ||
         std::string_view("!#$%&'*+-.^_`|~").find(c) != std::string_view::npos;
}

// Keeps only what Beast's parser lets through: a method of token characters, a target without
// controls or spaces, header values without controls but tab (bytes 0x80-0xFF stay).
std::string keep(std::string_view s, bool (*allowed)(char)) {
  std::string out;
  for (char c : s)
    if (allowed(c)) out += c;
  return out;
}
bool target_char(char c) { return static_cast<unsigned char>(c) > 0x20 && c != 0x7F; }
bool value_char(char c) { return c == '\t' || (static_cast<unsigned char>(c) >= 0x20 && c != 0x7F); }

struct FuzzRequest {
  HttpRequest http;
  bool upgrade = false, flying = false;
};

void set_header(FuzzRequest& r, std::string name, std::string value) {
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (name == "authorization")
    r.http.authorization = value;
  else if (name == "cookie")
    r.http.cookie = value;
  else if (name == "content-type")
    r.http.content_type = value;
  else if (name == "origin")
    r.http.origin = value;
  else if (name == "host")
    r.http.host = value;
  else if (name == "upgrade")
    r.upgrade = value == "websocket";
  else if (name == "x-fuzz-flying")
    r.flying = value == "1";
}

FuzzRequest request_of(fuzz::Input& in) {
  FuzzRequest r;
  const std::string_view first = in.line();
  const auto space = std::min(first.find(' '), first.size());
  r.http.method = keep(first.substr(0, space), is_token_char);
  r.http.target = keep(first.substr(std::min(space + 1, first.size())), target_char);
  for (std::string_view line = in.line(); !line.empty() && line != "\r"; line = in.line()) {
    const auto colon = std::min(line.find(':'), line.size());
    std::string value = keep(line.substr(std::min(colon + 1, line.size())), value_char);
    value.erase(0, value.find_first_not_of(" \t"));
    set_header(r, keep(line.substr(0, colon), is_token_char), std::move(value));
  }
  r.http.body = std::string(fuzz::Input::text(in.rest()));
  return r;
}

// %XX decoded (the API decodes route ids and queries before it may quote them).
std::string percent_decoded(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

// What the request carried, as the API read it: a response may quote any of it.
std::string carried(const HttpRequest& h) {
  return h.method + "\n" + h.target + "\n" + percent_decoded(h.target) + "\n" + h.authorization + "\n" + h.cookie +
         "\n" + h.content_type + "\n" + h.origin + "\n" + h.host + "\n" + h.body;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  const FuzzRequest r = request_of(in);
  fuzz::ApiFixture fixture(r.flying ? FlyingState::hovering : FlyingState::landed);
  server::detail::Api& api = fixture.api();
  const std::string quoted = carried(r.http);
  fuzz::check_response(api.handle(r.http), quoted);
  if (!r.upgrade) return 0;
  // What the session does before it hands a connection to the WebSocket stream.
  const auto auth = api.authorize(r.http, server::detail::Role::observer, true);
  if (auth.refusal)
    fuzz::check_response(*auth.refusal, quoted);
  else
    fuzz::check_stream_message(api.hello(auth.role));
  return 0;
}
