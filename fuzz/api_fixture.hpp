#pragma once
// The HTTP API as the server builds it, without sockets or threads: a real Pipeline (never
// started) over a vehicle that only answers, a RouteStore in a scratch folder holding one route,
// fixed tokens, the built-in world, and a web folder with a secret file beside it. Shared by the
// HTTP and WebSocket harnesses; each input gets a fresh one, so that inputs do not interact.

#include <memory>
#include <string_view>

#include "detail/api.hpp"
#include "semvtr/server/hub.hpp"

namespace semvtr::fuzz {

inline constexpr std::string_view kOperatorToken = "operator-token-0123456789abcdef";
inline constexpr std::string_view kObserverToken = "observer-token-0123456789abcdef";
inline constexpr std::string_view kRouteId = "lab-loop";
// The content of a file next to the web folder: no answer may ever contain it.
inline constexpr std::string_view kSecret = "SECRET-OUTSIDE-THE-WEB-FOLDER";

class ApiFixture {
 public:
  explicit ApiFixture(FlyingState vehicle_state);
  ~ApiFixture();
  server::detail::Api& api() { return *api_; }

 private:
  std::unique_ptr<RouteStore> store_;
  server::Hub hub_;
  std::unique_ptr<server::Pipeline> pipeline_;
  std::unique_ptr<server::detail::Api> api_;
};

// What every answer must be: a status in 100..599, a JSON body that parses when it says it is
// JSON (an error with its code and message), header lines without line breaks, no open redirect,
// nothing from outside the web folder.
// `request`: what the request carried, which the body may quote (e.g. the target in a 404).
void check_response(const server::detail::HttpResponse& response, std::string_view request);
// A stream message: a JSON object with a string "type".
void check_stream_message(std::string_view text);

}  // namespace semvtr::fuzz
