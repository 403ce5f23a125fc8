#include "detail/api.hpp"

#include <algorithm>
#include <cmath>

#include "detail/api_errors.hpp"
#include "detail/static_files.hpp"
#include "detail/wire_codec.hpp"

namespace semvtr::server::detail {

using nlohmann::json;

namespace {

std::vector<std::string> split_path(std::string_view path) {
  std::vector<std::string> out;
  std::size_t begin = 1;
  while (begin <= path.size()) {
    const std::size_t end = std::min(path.find('/', begin), path.size());
    out.emplace_back(path.substr(begin, end - begin));
    begin = end + 1;
  }
  return out;
}

// Where the token redirect sends the browser: the request's path on this origin. A browser
// reads "//host" and "/\host" as another host, so leading slashes and backslashes collapse to
// one slash; a path with anything but printable ASCII goes to "/".
std::string same_origin_path(std::string_view path) {
  std::string out = "/";
  std::size_t i = path.find_first_not_of("/\\");
  for (i = std::min(i, path.size()); i < path.size(); ++i) {
    const auto c = static_cast<unsigned char>(path[i]);
    if (c <= 0x20 || c >= 0x7f) return "/";
    out += c == '\\' ? '/' : path[i];
  }
  return out;
}

}  // namespace

std::string HttpRequest::path() const { return target.substr(0, target.find('?')); }
std::string HttpRequest::query() const {
  const auto q = target.find('?');
  return q == std::string::npos ? "" : target.substr(q + 1);
}

HttpResponse error_response(int status, std::string_view code, std::string_view message) {
  return json_response(status, error_json(code, message));
}

HttpResponse json_response(int status, const json& body) {
  HttpResponse r;
  r.status = status;
  r.body = dump(body);
  return r;
}

std::optional<std::string> query_value(std::string_view query, std::string_view key) {
  std::size_t begin = 0;
  while (begin <= query.size()) {
    const std::size_t end = std::min(query.find('&', begin), query.size());
    const std::string_view pair = query.substr(begin, end - begin);
    const std::size_t eq = pair.find('=');
    if (pair.substr(0, eq) == key) return eq == std::string_view::npos ? "" : percent_decode(pair.substr(eq + 1));
    begin = end + 1;
  }
  return std::nullopt;
}

static std::string cookie_token(std::string_view cookie) {
  std::size_t begin = 0;
  while (begin < cookie.size()) {
    std::size_t end = std::min(cookie.find(';', begin), cookie.size());
    std::string_view pair = cookie.substr(begin, end - begin);
    while (!pair.empty() && pair.front() == ' ') pair.remove_prefix(1);
    if (pair.starts_with("semvtr_token=")) return std::string(pair.substr(13));
    begin = end + 1;
  }
  return {};
}

static bool own_origin(const HttpRequest& r) { return r.origin.empty() || r.origin == "http://" + r.host; }

// The token a request carries: its bearer token, else its cookie's (then `by_cookie`).
static std::string presented_token(const HttpRequest& r, bool& by_cookie) {
  by_cookie = !r.authorization.starts_with("Bearer ");
  return by_cookie ? cookie_token(r.cookie) : r.authorization.substr(7);
}

Role Api::presented_role(const HttpRequest& r) const {
  bool by_cookie = false;
  const Role role = tokens_.role_of(presented_token(r, by_cookie));
  return by_cookie && !own_origin(r) ? Role::none : role;
}

Authorization Api::authorize(const HttpRequest& r, Role needed, bool check_origin) const {
  Authorization out;
  const bool same_origin = own_origin(r);
  if (check_origin && !same_origin) {
    out.refusal = error_response(403, "forbidden", "cross-origin request refused (Origin " + r.origin + ")");
    return out;
  }
  bool by_cookie = false;
  const std::string token = presented_token(r, by_cookie);
  out.role = tokens_.role_of(token);
  if (out.role == Role::none) {
    out.refusal = error_response(
        401, "unauthorized",
        token.empty()
            ? "a token is needed: open the URL printed by 'semvtr serve' or send Authorization: Bearer <token>"
            : "unknown token");
  } else if (by_cookie && !same_origin) {
    out.refusal = error_response(403, "forbidden", "cross-origin request refused (Origin " + r.origin + ")");
  } else if (needed == Role::operator_ && out.role != Role::operator_) {
    out.refusal = error_response(403, "forbidden", "this needs the operator token (observers can only watch)");
  }
  return out;
}

Api::Api(Pipeline& pipeline, RouteStore& store, const Tokens& tokens, std::filesystem::path web_dir,
         std::string version)
    : pipeline_(pipeline), store_(store), tokens_(tokens), web_dir_(std::move(web_dir)), version_(std::move(version)) {
  add_status_routes();
  add_route_store_routes();
  add_flight_routes();
  add_mission_routes();
  add_stream_routes();
  openapi_ = openapi_document(routes());
}

void Api::add(std::string method, std::string pattern, Role role, RouteDoc doc, Handler handler) {
  routes_.push_back({{std::move(method), std::move(pattern), role, std::move(doc)}, std::move(handler), {}});
}

void Api::add_stream(std::string pattern, bool websocket, RouteDoc doc, StreamStart start) {
  routes_.push_back({{"GET", std::move(pattern), Role::observer, std::move(doc)}, {}, std::move(start), websocket});
}

std::vector<RouteSpec> Api::routes() const {
  std::vector<RouteSpec> out;
  for (const auto& r : routes_) out.push_back(r.spec);
  return out;
}

ApiAnswer::ApiAnswer(StreamHandover to) : handover(to) {
  if (to.session == StreamHandover::Session::websocket) {
    status = 101;
    content_type.clear();
  } else {
    content_type = "multipart/x-mixed-replace; boundary=semvtrframe";
  }
}

ApiAnswer Api::handle(const HttpRequest& request) {
  try {
    return request.upgrade ? upgrade(request) : dispatch(request);
  } catch (const ApiError& e) {
    return error_response(e.status, e.code, e.message);
  } catch (const MissionError& e) {
    const ApiError error = http_error(e);
    return error_response(error.status, error.code, error.message);
  } catch (const StoreError& e) {
    const ApiError error = http_error(e);
    return error_response(error.status, error.code, error.message);
  } catch (const std::exception& e) {
    return error_response(500, "internal", e.what());
  }
}

const Api::Route* Api::find(const std::string& path, const std::string& method, Params& params,
                            std::string& allowed) const {
  const auto segments = split_path(path);
  for (const auto& route : routes_) {
    const auto pattern = split_path(route.spec.pattern);
    if (pattern.size() != segments.size()) continue;
    params.clear();
    bool match = true;
    for (std::size_t i = 0; i < pattern.size() && match; ++i) {
      if (!pattern[i].empty() && pattern[i].front() == '{') {
        auto decoded = percent_decode(segments[i]);
        if (!decoded) fail(400, "bad_request", "malformed percent-encoding in the path");
        params.push_back(std::move(*decoded));
      } else {
        match = pattern[i] == segments[i];
      }
    }
    if (!match) continue;
    if (route.spec.method == method) return &route;
    allowed += (allowed.empty() ? "" : ", ") + route.spec.method;
  }
  return nullptr;
}

ApiAnswer Api::dispatch(const HttpRequest& request) {
  const std::string path = request.path();
  if (!path.starts_with("/api/")) {
    if (auto redirect = token_redirect(request)) return *redirect;
    if (request.method != "GET" && request.method != "HEAD")
      return error_response(405, "method_not_allowed", request.method + " is not allowed on static files");
    return serve_static(request);
  }
  Params params;
  std::string allowed;
  if (const Route* route = find(path, request.method, params, allowed)) return answer(*route, request, params);
  if (!allowed.empty()) {
    auto r = error_response(405, "method_not_allowed", request.method + " is not allowed on " + path);
    r.headers.emplace_back("Allow", allowed);
    return r;
  }
  return error_response(404, "not_found", "no such endpoint: " + path);
}

ApiAnswer Api::answer(const Route& route, const HttpRequest& request, const Params& params) {
  const Authorization auth = authorize(request, route.spec.role, route.websocket && request.upgrade);
  if (auth.refusal) return *auth.refusal;
  if (route.websocket && !request.upgrade)
    fail(400, "bad_request", route.spec.pattern + " is a WebSocket: send an Upgrade request");
  if (route.stream) return ApiAnswer(route.stream(request, auth.role));
  return route.handler(request, params, auth.role);
}

// Only a WebSocket route takes an upgrade; a refusal closes the connection.
ApiAnswer Api::upgrade(const HttpRequest& request) {
  const auto route = std::find_if(routes_.begin(), routes_.end(), [path = request.path()](const Route& r) {
    return r.websocket && r.spec.pattern == path;
  });
  if (route == routes_.end()) {
    ApiAnswer refused = error_response(404, "not_found", "no WebSocket at " + request.path());
    refused.close = true;
    return refused;
  }
  ApiAnswer out = answer(*route, request, {});
  out.close = !out.handover;
  return out;
}

std::optional<HttpResponse> Api::token_redirect(const HttpRequest& request) const {
  const auto token = query_value(request.query(), "token");
  if (!token || request.method != "GET") return std::nullopt;
  if (tokens_.role_of(*token) == Role::none) return error_response(401, "unauthorized", "unknown token");
  HttpResponse r;
  r.status = 303;
  r.content_type = "text/plain";
  r.headers.emplace_back("Location", same_origin_path(request.path()));
  r.headers.emplace_back("Set-Cookie", "semvtr_token=" + *token + "; Path=/; HttpOnly; SameSite=Strict");
  r.headers.emplace_back("Cache-Control", "no-store");
  return r;
}

HttpResponse Api::serve_static(const HttpRequest& request) const {
  auto file = read_static(web_dir_, request.path());
  if (!file) return error_response(404, "not_found", "no such file: " + request.path());
  HttpResponse r;
  r.content_type = file->content_type;
  r.body = std::move(file->body);
  r.headers.emplace_back("Cache-Control", "no-cache");
  r.headers.emplace_back("X-Content-Type-Options", "nosniff");
  return r;
}

std::string Api::hello(Role role) const {
  return dump(hello_json(to_string(role), version_, pipeline_.describe(), pipeline_.simulator() != nullptr,
                         pipeline_.camera(), pipeline_.config().deadman));
}

std::optional<std::string> Api::on_stream_message(Role role, std::string_view text) {
  const json m = json::parse(text, nullptr, false);
  if (m.is_discarded() || !m.is_object()) return stream_error("bad_request", "a message must be a JSON object");
  if (!m.contains("type") || !m["type"].is_string()) return stream_error("bad_request", "type: expected a string");
  const std::string type = m["type"];
  if (type == "ping") return dump(pong_json(m.value("id", json(nullptr))));
  if (type != "stick" && type != "stop" && type != "emergency")
    return stream_error("bad_request", "unknown message type '" + type + "'");
  if (role != Role::operator_) return stream_error("forbidden", "observers cannot pilot");
  try {
    if (type == "emergency") {
      pipeline_.emergency();
    } else if (type == "stop") {
      pipeline_.stop_mission("stopped by the operator");
    } else {
      VelocityCommand c;
      const std::pair<const char*, double*> axes[] = {
          {"forward", &c.forward}, {"lateral", &c.lateral}, {"vertical", &c.vertical}, {"yaw_rate", &c.yaw_rate}};
      for (const auto& [key, _] : m.items())
        if (key != "type" &&
            std::none_of(std::begin(axes), std::end(axes), [&name = key](auto& a) { return name == a.first; }))
          return stream_error("bad_request", "stick." + key + ": unknown field");
      for (const auto& [key, value] : axes) {
        if (!m.contains(key)) continue;
        if (!m[key].is_number() || !std::isfinite(m[key].get<double>()) || std::abs(m[key].get<double>()) > 1)
          return stream_error("bad_request", std::string("stick.") + key + ": expected a number in -1..1");
        *value = m[key].get<double>();
      }
      pipeline_.stick(c);
    }
  } catch (const MissionError& e) {
    return stream_error(http_error(e).code, e.what());
  }
  return std::nullopt;
}

}  // namespace semvtr::server::detail
