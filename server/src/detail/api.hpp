#pragma once
// The REST API and the stream protocol, free of any networking: a request in, a response out.
// The sessions (Beast) translate to and from these plain values.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "detail/tokens.hpp"
#include "semvtr/drone/world.hpp"
#include "semvtr/server/pipeline.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr::server::detail {

struct HttpRequest {
  std::string method;   // "GET", "POST", ...
  std::string target;   // as sent: path and query
  std::string authorization, cookie, content_type, origin, host;
  std::string body;
  std::string path() const;   // target before '?', still percent-encoded
  std::string query() const;  // after '?'
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

HttpResponse error_response(int status, std::string_view code, std::string_view message);
HttpResponse json_response(int status, const nlohmann::json& body);
// The value of `key` in a query string ("a=1&token=x"), percent-decoded.
std::optional<std::string> query_value(std::string_view query, std::string_view key);

// Who is asking, or why not (401/403 already as a response).
struct Authorization {
  Role role = Role::none;
  std::optional<HttpResponse> refusal;
};

struct RouteSpec {
  std::string method, pattern;  // pattern in OpenAPI form: "/api/routes/{id}"
  Role role;                     // the least role allowed
};

class Api {
 public:
  Api(Pipeline& pipeline, RouteStore& store, const Tokens& tokens, std::optional<World> world,
      std::filesystem::path web_dir, std::string version);

  HttpResponse handle(const HttpRequest& request);
  // For the WebSocket and MJPEG endpoints, handled by their sessions.
  Authorization authorize(const HttpRequest& request, Role needed, bool check_origin) const;
  std::string hello(Role role) const;
  // A client's stream message; returns the reply to send back, if any.
  std::optional<std::string> on_stream_message(Role role, std::string_view text);

  // Every route the server serves (the OpenAPI document must list exactly these).
  std::vector<RouteSpec> routes() const;

 private:
  using Params = std::vector<std::string>;
  using Handler = std::function<HttpResponse(const HttpRequest&, const Params&, Role)>;
  struct Route {
    RouteSpec spec;
    Handler handler;
  };
  void add(std::string method, std::string pattern, Role role, Handler handler);
  HttpResponse dispatch(const HttpRequest& request);
  std::optional<HttpResponse> token_redirect(const HttpRequest& request) const;
  HttpResponse serve_static(const HttpRequest& request) const;

  Pipeline& pipeline_;
  RouteStore& store_;
  const Tokens& tokens_;
  std::optional<World> world_;
  std::filesystem::path web_dir_;
  std::string version_;
  std::vector<Route> routes_;
};

// The OpenAPI 3 document served at /api/openapi.json.
const char* openapi_document();

}  // namespace semvtr::server::detail
