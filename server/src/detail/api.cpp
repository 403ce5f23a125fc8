#include "detail/api.hpp"

#include <charconv>
#include <cmath>

#include "detail/wire_codec.hpp"
#include "detail/static_files.hpp"

namespace semvtr::server::detail {

using nlohmann::json;

namespace {

// A refusal with its status; thrown by handlers and turned into the error shape.
struct ApiError {
  int status;
  std::string code, message;
};

[[noreturn]] void fail(int status, std::string code, std::string message) {
  throw ApiError{status, std::move(code), std::move(message)};
}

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

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

// The request body as a JSON object; an empty body is {} when `allow_empty`.
json parse_object(const HttpRequest& r, bool allow_empty) {
  if (r.body.empty()) {
    if (allow_empty) return json::object();
    fail(400, "invalid_json", "expected a JSON object body");
  }
  if (!starts_with(r.content_type, "application/json"))
    fail(415, "unsupported_media_type", "the body must be application/json");
  json body = json::parse(r.body, nullptr, false);
  if (body.is_discarded()) fail(400, "invalid_json", "the body is not valid JSON");
  if (!body.is_object()) fail(400, "invalid_json", "the body must be a JSON object");
  return body;
}

void only_fields(const json& body, std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, _] : body.items())
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      fail(400, "bad_request", "body." + key + ": unknown field");
}

std::optional<std::string> string_field(const json& body, const char* key, bool required,
                                        std::size_t max_length = 200) {
  if (!body.contains(key)) {
    if (required) fail(400, "bad_request", std::string("body.") + key + ": missing");
    return std::nullopt;
  }
  if (!body[key].is_string()) fail(400, "bad_request", std::string("body.") + key + ": expected a string");
  std::string value = body[key].get<std::string>();
  if (value.empty() || value.size() > max_length)
    fail(400, "bad_request", std::string("body.") + key + ": expected 1.." + std::to_string(max_length) + " characters");
  return value;
}

std::string route_id_param(const std::string& id) {
  if (!is_valid_route_id(id))
    fail(400, "bad_request", "'" + id + "' is not a route id (1..64 characters of A-Z a-z 0-9 _ . -, not starting with '.')");
  return id;
}

std::int64_t index_param(const std::string& text) {
  std::int64_t value = -1;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value < 0 || text.size() > 12)
    fail(400, "bad_request", "'" + text + "' is not a keyframe index");
  return value;
}

HttpResponse store_error(const StoreError& e) {
  switch (e.kind) {
    case StoreError::Kind::bad_id: return error_response(400, "bad_request", e.what());
    case StoreError::Kind::not_found: return error_response(404, "not_found", e.what());
    case StoreError::Kind::already_exists: return error_response(409, "conflict", e.what());
    default: return error_response(500, "internal", e.what());
  }
}

// A MissionError's HTTP status and error code, one table for the REST and the stream answers.
std::pair<int, const char*> mission_error_code(MissionError::Kind kind) {
  switch (kind) {
    case MissionError::Kind::invalid: return {400, "bad_request"};
    case MissionError::Kind::not_found: return {404, "not_found"};
    case MissionError::Kind::conflict: return {409, "conflict"};
    case MissionError::Kind::unavailable: return {503, "unavailable"};
  }
  return {500, "internal"};
}

HttpResponse mission_error(const MissionError& e) {
  const auto [status, code] = mission_error_code(e.kind);
  return error_response(status, code, e.what());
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

// The schema of a configuration profile's name.
json profile_schema() { return {{"type", "string"}, {"enum", {"default", "paper"}}}; }

// A JSON request body: an object of exactly these properties, the `required` ones needed.
json body_schema(json properties, std::vector<std::string> required) {
  return {{"type", "object"}, {"additionalProperties", false}, {"properties", std::move(properties)},
          {"required", std::move(required)}};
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
    if (starts_with(pair, "semvtr_token=")) return std::string(pair.substr(13));
    begin = end + 1;
  }
  return {};
}

static bool own_origin(const HttpRequest& r) { return r.origin.empty() || r.origin == "http://" + r.host; }

// The token a request carries: its bearer token, else its cookie's (then `by_cookie`).
static std::string presented_token(const HttpRequest& r, bool& by_cookie) {
  by_cookie = !starts_with(r.authorization, "Bearer ");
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
    out.refusal = error_response(401, "unauthorized",
                                 token.empty() ? "a token is needed: open the URL printed by 'semvtr serve' or send Authorization: Bearer <token>"
                                               : "unknown token");
  } else if (by_cookie && !same_origin) {
    out.refusal = error_response(403, "forbidden", "cross-origin request refused (Origin " + r.origin + ")");
  } else if (needed == Role::operator_ && out.role != Role::operator_) {
    out.refusal = error_response(403, "forbidden", "this needs the operator token (observers can only watch)");
  }
  return out;
}

Api::Api(Pipeline& pipeline, RouteStore& store, const Tokens& tokens, std::optional<World> world,
         std::filesystem::path web_dir, std::string version)
    : pipeline_(pipeline),
      store_(store),
      tokens_(tokens),
      world_(std::move(world)),
      web_dir_(std::move(web_dir)),
      version_(std::move(version)) {
  using R = const HttpRequest&;
  using P = const Params&;
  const auto status = [this] { return json_response(200, pipeline_.status()); };

  add("GET", "/api/status", Role::observer,
      RouteDoc("Mission state, flying state, telemetry, route, keyframe, score, detector rate and latency"), [=](R, P, Role) { return status(); });
  add("GET", "/api/whoami", Role::observer, RouteDoc("The caller's role: operator or observer"),
      [](R, P, Role role) { return json_response(200, {{"role", to_string(role)}}); });
  add("GET", "/api/openapi.json", Role::observer, RouteDoc("This document"), [this](R, P, Role) {
    HttpResponse r;
    r.body = openapi_;
    return r;
  });
  add("GET", "/api/config", Role::observer,
      RouteDoc("A configuration profile (default: the server's)").query_param("profile", profile_schema()), [this](R r, P, Role) {
    const auto profile = query_value(r.query(), "profile");
    try {
      return json_response(200, to_json(profile ? Config::named(*profile) : pipeline_.config().mission));
    } catch (const std::invalid_argument& e) {
      fail(400, "bad_request", std::string("profile: ") + e.what());
    }
  });
  add("GET", "/api/world", Role::observer, RouteDoc("Top-down map of the simulated world (simulator only, else 404)"), [this](R, P, Role) {
    if (!world_) fail(404, "not_found", "there is no world map: the drone is not the simulator");
    return json_response(200, world_json(*world_));
  });
  add("GET", "/api/routes", Role::observer, RouteDoc("Every stored route's manifest, oldest first"), [this](R, P, Role) {
    json routes = json::array();
    for (const auto& m : store_.list()) routes.push_back(manifest_json(m));
    return json_response(200, {{"routes", routes}});
  });
  add("GET", "/api/routes/{id}", Role::observer, RouteDoc("A route: manifest, configuration and keyframes"), [this](R, P p, Role) {
    return json_response(200, route_json(store_.load(route_id_param(p[0]))));
  });
  add("PATCH", "/api/routes/{id}", Role::operator_,
      RouteDoc("Rename a route").takes(body_schema({{"name", {{"type", "string"}}}}, {"name"})), [this](R r, P p, Role) {
    const std::string id = route_id_param(p[0]);
    const json body = parse_object(r, false);
    only_fields(body, {"name"});
    return json_response(200, manifest_json(store_.rename(id, *string_field(body, "name", true))));
  });
  add("DELETE", "/api/routes/{id}", Role::operator_, RouteDoc("Delete a route (409 while in use)"), [this](R, P p, Role) {
    const std::string id = route_id_param(p[0]);
    if (pipeline_.route_in_use(id)) fail(409, "conflict", "route " + id + " is in use by the mission: stop it first");
    store_.remove(id);
    return json_response(200, {{"deleted", id}});
  });
  add("GET", "/api/routes/{id}/keyframes/{k}", Role::observer, RouteDoc("One keyframe: time, pose, objects"), [this](R, P p, Role) {
    const std::string id = route_id_param(p[0]);
    const std::int64_t k = index_param(p[1]);
    const auto loaded = store_.load(id);
    if (k >= std::int64_t(loaded.route.keyframes.size()))
      fail(404, "not_found", "route " + id + " has " + std::to_string(loaded.route.keyframes.size()) + " keyframes");
    return json_response(200, keyframe_json(loaded.route.keyframes[std::size_t(k)], k));
  });
  add("GET", "/api/routes/{id}/keyframes/{k}/thumbnail.jpg", Role::observer,
      RouteDoc("A keyframe's camera thumbnail").answers(200, "JPEG thumbnail", "image/jpeg").error(404),
      [this](R, P p, Role) {
    const std::string id = route_id_param(p[0]);
    const std::int64_t k = index_param(p[1]);
    if (!store_.exists(id)) fail(404, "not_found", "no route " + id);
    const auto jpeg = store_.thumbnail(id, k);
    if (!jpeg) fail(404, "not_found", "no thumbnail for keyframe " + std::to_string(k) + " of route " + id);
    HttpResponse out;
    out.content_type = "image/jpeg";
    out.body.assign(jpeg->begin(), jpeg->end());
    out.headers.emplace_back("Cache-Control", "max-age=3600");
    return out;
  });
  add("POST", "/api/teach", Role::operator_,
      RouteDoc("Start teaching a route (takes off if needed)")
          .takes(body_schema({{"name", {{"type", "string"}}}, {"pilot", {{"type", "string"}, {"enum", {"manual", "autopilot"}}}}}, {"name"}))
          .answers(201, "Teaching (or taking off to teach)")
          .error(409),
      [=, this](R r, P, Role) {
    const json body = parse_object(r, false);
    only_fields(body, {"name", "pilot"});
    const std::string name = *string_field(body, "name", true);
    const std::string pilot = string_field(body, "pilot", false, 20).value_or("manual");
    if (pilot != "manual" && pilot != "autopilot")
      fail(400, "bad_request", "body.pilot: expected \"manual\" or \"autopilot\"");
    const auto manifest = pipeline_.teach(name, pilot == "manual" ? Pilot::manual : Pilot::autopilot);
    return json_response(201, {{"route", manifest_json(manifest)}, {"status", pipeline_.status()}});
  });
  add("POST", "/api/teach/stop", Role::operator_, RouteDoc("End teaching and save the route"), [this](R r, P, Role) {
    only_fields(parse_object(r, true), {});
    const auto manifest = pipeline_.stop_teach();
    return json_response(200, {{"route", manifest_json(manifest)}, {"status", pipeline_.status()}});
  });
  add("POST", "/api/repeat", Role::operator_,
      RouteDoc("Relocalize and repeat a route (takes off if needed)")
          .takes(body_schema({{"route", {{"type", "string"}}}, {"profile", profile_schema()}, {"config", {{"type", "object"}}}}, {"route"})),
      [=, this](R r, P, Role) {
    const json body = parse_object(r, false);
    only_fields(body, {"route", "profile", "config"});
    const std::string route = *string_field(body, "route", true, 64);
    const auto profile = string_field(body, "profile", false, 64);
    if (body.contains("config") && !body["config"].is_object())
      fail(400, "bad_request", "body.config: expected an object");
    pipeline_.repeat(route, profile, body.value("config", json::object()));
    return status();
  });
  const auto command = [=, this](std::string pattern, std::string summary, std::function<void()> action) {
    add("POST", std::move(pattern), Role::operator_, RouteDoc(std::move(summary)), [=](R r, P, Role) {
      only_fields(parse_object(r, true), {});
      action();
      return status();
    });
  };
  command("/api/stop", "Abort any mission to hover", [this] { pipeline_.stop_mission("stopped by the operator"); });
  command("/api/drone/takeoff", "Take off", [this] { pipeline_.takeoff(); });
  command("/api/drone/land", "Stop any mission and land", [this] { pipeline_.land(); });
  command("/api/drone/emergency", "Cut the motors at once", [this] { pipeline_.emergency(); });
  command("/api/sim/reset", "Simulator only: put the drone landed at the start of the teach path", [this] { pipeline_.reset_simulator(); });
  // Served by their own sessions; reaching the router means the request was not an upgrade.
  add("GET", "/api/stream", Role::observer,
      RouteDoc("WebSocket upgrade: the live JSON streams and manual piloting (docs/api.md)").answers(101, "Switching protocols", ""),
      [](R, P, Role) -> HttpResponse {
    fail(400, "bad_request", "/api/stream is a WebSocket: send an Upgrade request");
  });
  add("GET", "/api/video.mjpg", Role::observer,
      RouteDoc("The camera with detections drawn, multipart MJPEG")
          .query_param("fps", {{"type", "integer"}, {"minimum", 1}, {"maximum", 30}})
          .answers(200, "multipart/x-mixed-replace; boundary=semvtrframe", "multipart/x-mixed-replace"),
      [](R, P, Role) -> HttpResponse {
    fail(500, "internal", "the video stream was not started");
  });
  openapi_ = openapi_document(routes());
}

void Api::add(std::string method, std::string pattern, Role role, RouteDoc doc, Handler handler) {
  routes_.push_back({{std::move(method), std::move(pattern), role, std::move(doc)}, std::move(handler)});
}

std::vector<RouteSpec> Api::routes() const {
  std::vector<RouteSpec> out;
  for (const auto& r : routes_) out.push_back(r.spec);
  return out;
}

HttpResponse Api::handle(const HttpRequest& request) {
  try {
    return dispatch(request);
  } catch (const ApiError& e) {
    return error_response(e.status, e.code, e.message);
  } catch (const MissionError& e) {
    return mission_error(e);
  } catch (const StoreError& e) {
    return store_error(e);
  } catch (const std::exception& e) {
    return error_response(500, "internal", e.what());
  }
}

HttpResponse Api::dispatch(const HttpRequest& request) {
  const std::string path = request.path();
  if (!starts_with(path, "/api/")) {
    if (auto redirect = token_redirect(request)) return *redirect;
    if (request.method != "GET" && request.method != "HEAD")
      return error_response(405, "method_not_allowed", request.method + " is not allowed on static files");
    return serve_static(request);
  }
  const auto segments = split_path(path);
  std::string allowed;
  for (const auto& route : routes_) {
    const auto pattern = split_path(route.spec.pattern);
    if (pattern.size() != segments.size()) continue;
    Params params;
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
    if (route.spec.method != request.method) {
      allowed += (allowed.empty() ? "" : ", ") + route.spec.method;
      continue;
    }
    const Authorization auth = authorize(request, route.spec.role, false);
    if (auth.refusal) return *auth.refusal;
    return route.handler(request, params, auth.role);
  }
  if (!allowed.empty()) {
    auto r = error_response(405, "method_not_allowed", request.method + " is not allowed on " + path);
    r.headers.emplace_back("Allow", allowed);
    return r;
  }
  return error_response(404, "not_found", "no such endpoint: " + path);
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
  return dump(message("hello", {{"role", to_string(role)},
                                {"version", version_},
                                {"drone", pipeline_.describe()},
                                {"simulator", pipeline_.has_simulator()},
                                {"camera", camera_json(pipeline_.camera())},
                                {"deadman_ms", pipeline_.config().deadman.count()}}));
}

std::optional<std::string> Api::on_stream_message(Role role, std::string_view text) {
  const json m = json::parse(text, nullptr, false);
  if (m.is_discarded() || !m.is_object()) return stream_error("bad_request", "a message must be a JSON object");
  if (!m.contains("type") || !m["type"].is_string()) return stream_error("bad_request", "type: expected a string");
  const std::string type = m["type"];
  if (type == "ping") return dump(message("pong", {{"id", m.value("id", json(nullptr))}}));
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
        if (key != "type" && std::none_of(std::begin(axes), std::end(axes), [&name = key](auto& a) { return name == a.first; }))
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
    return stream_error(mission_error_code(e.kind).second, e.what());
  }
  return std::nullopt;
}

}  // namespace semvtr::server::detail
