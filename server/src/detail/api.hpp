#pragma once
// The REST API and the stream protocol, free of any networking: a request in, an answer out.
// The answer is a response, or the connection handed to a streaming session (the WebSocket of
// /api/stream, the MJPEG of /api/video.mjpg). The sessions (Beast) translate to and from
// these plain values. The route table is built in api_routes.cpp, by what the routes serve.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "detail/tokens.hpp"
#include "detail/wire_codec.hpp"
#include "semvtr/server/pipeline.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr::server::detail {

struct HttpRequest {
  std::string method;  // "GET", "POST", ...
  std::string target;  // as sent: path and query
  std::string authorization, cookie, content_type, origin, host;
  std::string body;
  bool upgrade = false;       // a WebSocket upgrade
  std::string path() const;   // target before '?', still percent-encoded
  std::string query() const;  // after '?'
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

// A connection the API hands to a streaming session instead of answering it.
struct StreamHandover {
  enum class Session { websocket, mjpeg } session;
  Role role;            // of the token presented
  double max_fps = 30;  // MJPEG: the client's ?fps
};

// What the API makes of a request: the response to send, or (`handover`) the session to start;
// its response part then says what that session sends (101, or the multipart stream).
struct ApiAnswer : HttpResponse {
  ApiAnswer(HttpResponse response) : HttpResponse(std::move(response)) {}  // NOLINT: implicit
  explicit ApiAnswer(StreamHandover to);
  std::optional<StreamHandover> handover;
  bool close = false;  // the connection closes after the response, whatever keep-alive says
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

// What the OpenAPI document says of a route beyond its method, path and role (the path's {id}
// and {k} are described by name). Built as RouteDoc("summary").takes(schema).error(409).
struct RouteDoc {
  RouteDoc(std::string summary_) : summary(std::move(summary_)) {}  // NOLINT: implicit from the summary
  RouteDoc& takes(nlohmann::json schema) { return body = std::move(schema), *this; }
  RouteDoc& query_param(std::string name, nlohmann::json schema) {
    return query.emplace_back(std::move(name), std::move(schema)), *this;
  }
  RouteDoc& answers(int code, std::string what, std::string type = "application/json") {
    status = code, description = std::move(what), content_type = std::move(type);
    return *this;
  }
  RouteDoc& error(int code) { return errors.push_back(code), *this; }

  std::string summary;
  nlohmann::json body;                                        // the request body's schema; null: none
  std::vector<std::pair<std::string, nlohmann::json>> query;  // query parameters and their schemas
  int status = 200;                                           // on success ...
  std::string description = "OK";
  std::string content_type = "application/json";  // ... and its body's type; empty: none
  std::vector<int> errors;                        // documented besides 401 and 403
};

struct RouteSpec {
  std::string method, pattern;  // pattern in OpenAPI form: "/api/routes/{id}"
  Role role;                    // the least role allowed
  RouteDoc doc;
};

class Api {
 public:
  Api(Pipeline& pipeline, RouteStore& store, const Tokens& tokens, std::filesystem::path web_dir, std::string version);

  ApiAnswer handle(const HttpRequest& request);
  // The refusal of a request without the `needed` role; `check_origin` refuses cross-origin
  // requests even with a bearer token (the WebSocket: browsers do not guard it).
  Authorization authorize(const HttpRequest& request, Role needed, bool check_origin) const;
  // The role of the valid token the request presents (none without one), whatever it asks for;
  // a cookie counts only from the server's own origin.
  Role presented_role(const HttpRequest& request) const;
  std::string hello(Role role) const;
  // A client's stream message; returns the reply to send back, if any.
  std::optional<std::string> on_stream_message(Role role, std::string_view text);

  // Every route the server serves (the OpenAPI document must list exactly these).
  std::vector<RouteSpec> routes() const;

 private:
  using Params = std::vector<std::string>;
  using Handler = std::function<HttpResponse(const HttpRequest&, const Params&, Role)>;
  using StreamStart = std::function<StreamHandover(const HttpRequest&, Role)>;
  struct Route {
    RouteSpec spec;
    Handler handler;         // answers the request, or
    StreamStart stream;      // hands the connection to a streaming session
    bool websocket = false;  // upgrade requests only, their Origin checked
  };
  // The route table (api_routes.cpp), in the order the OpenAPI document and Allow list them.
  void add_status_routes();
  void add_route_store_routes();
  void add_flight_routes();  // api_flights.cpp
  void add_mission_routes();
  void add_stream_routes();
  void add(std::string method, std::string pattern, Role role, RouteDoc doc, Handler handler);
  void add_stream(std::string pattern, bool websocket, RouteDoc doc, StreamStart start);
  HttpResponse status() const;  // GET /api/status, also the answer of most orders

  ApiAnswer dispatch(const HttpRequest& request);
  ApiAnswer upgrade(const HttpRequest& request);
  ApiAnswer answer(const Route& route, const HttpRequest& request, const Params& params);
  // The route at `path` for `method`; else none, with the methods the path has in `allowed`.
  const Route* find(const std::string& path, const std::string& method, Params& params, std::string& allowed) const;
  std::optional<HttpResponse> token_redirect(const HttpRequest& request) const;
  HttpResponse serve_static(const HttpRequest& request) const;

  Pipeline& pipeline_;
  RouteStore& store_;
  const Tokens& tokens_;
  std::filesystem::path web_dir_;
  std::string version_;
  std::vector<Route> routes_;
  std::string openapi_;  // the document, made once every route is added
};

// The OpenAPI 3 document served at /api/openapi.json: exactly these routes.
std::string openapi_document(const std::vector<RouteSpec>& routes);

}  // namespace semvtr::server::detail
