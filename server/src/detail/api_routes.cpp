// The API's route table, by what the routes serve. Each handler reads and checks its request,
// asks the pipeline or the route store, and answers with the JSON of the wire codec.

#include <charconv>

#include "detail/api.hpp"
#include "detail/api_errors.hpp"

namespace semvtr::server::detail {

using nlohmann::json;
using R = const HttpRequest&;
using P = const std::vector<std::string>&;

namespace {

// The request body as a JSON object; an empty body is {} when `allow_empty`.
json parse_object(const HttpRequest& r, bool allow_empty) {
  if (r.body.empty()) {
    if (allow_empty) return json::object();
    fail(400, "invalid_json", "expected a JSON object body");
  }
  if (!r.content_type.starts_with("application/json"))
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
    fail(400, "bad_request",
         std::string("body.") + key + ": expected 1.." + std::to_string(max_length) + " characters");
  return value;
}

std::string route_id_param(const std::string& id) {
  if (!is_valid_route_id(id))
    fail(400, "bad_request",
         "'" + id + "' is not a route id (1..64 characters of A-Z a-z 0-9 _ . -, not starting with '.')");
  return id;
}

std::int64_t index_param(const std::string& text) {
  std::int64_t value = -1;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value < 0 || text.size() > 12)
    fail(400, "bad_request", "'" + text + "' is not a keyframe index");
  return value;
}

// The schema of a configuration profile's name.
json profile_schema() { return {{"type", "string"}, {"enum", {"default", "paper"}}}; }

// A JSON request body: an object of exactly these properties, the `required` ones needed.
json body_schema(json properties, std::vector<std::string> required) {
  return {{"type", "object"},
          {"additionalProperties", false},
          {"properties", std::move(properties)},
          {"required", std::move(required)}};
}

// ?fps of the video: frames a second at most, 1..30 (30 without it).
double fps_param(const HttpRequest& r) {
  const auto value = query_value(r.query(), "fps");
  if (!value) return 30;
  double fps = -1;
  try {
    fps = std::stod(*value);
  } catch (const std::exception&) {
    fps = -1;  // not a number: refused below
  }
  if (!(fps >= 1 && fps <= 30)) fail(400, "bad_request", "fps: expected a number in 1..30");
  return fps;
}

}  // namespace

HttpResponse Api::status() const { return json_response(200, pipeline_.status()); }

// What the server is: its status, the caller's role, this API, the configuration, the world.
void Api::add_status_routes() {
  add("GET", "/api/status", Role::observer,
      RouteDoc("Mission state, flying state, telemetry, route, keyframe, score, detector rate and latency"),
      [this](R, P, Role) { return status(); });
  add("GET", "/api/whoami", Role::observer, RouteDoc("The caller's role: operator or observer"), [](R, P, Role role) {
    return json_response(200, {{"role", to_string(role)}});
  });
  add("GET", "/api/openapi.json", Role::observer, RouteDoc("This document"), [this](R, P, Role) {
    HttpResponse r;
    r.body = openapi_;
    return r;
  });
  add("GET", "/api/config", Role::observer,
      RouteDoc("A configuration profile (default: the server's)").query_param("profile", profile_schema()),
      [this](R r, P, Role) {
        const auto profile = query_value(r.query(), "profile");
        try {
          return json_response(200, to_json(profile ? Config::named(*profile) : pipeline_.config().mission));
        } catch (const std::invalid_argument& e) {
          fail(400, "bad_request", std::string("profile: ") + e.what());
        }
      });
  add("GET", "/api/world", Role::observer, RouteDoc("Top-down map of the simulated world (simulator only, else 404)"),
      [this](R, P, Role) {
        const SimulatorControl* simulator = pipeline_.simulator();
        if (!simulator) fail(404, "not_found", "there is no world map: the drone is not the simulator");
        return json_response(200, world_json(simulator->world()));
      });
}

// The stored routes: list, read, rename, delete, keyframes and their thumbnails.
void Api::add_route_store_routes() {
  add("GET", "/api/routes", Role::observer, RouteDoc("Every stored route's manifest, oldest first"),
      [this](R, P, Role) {
        json routes = json::array();
        for (const auto& m : store_.list()) routes.push_back(manifest_json(m));
        return json_response(200, {{"routes", routes}});
      });
  add("GET", "/api/routes/{id}", Role::observer, RouteDoc("A route: manifest, configuration and keyframes"),
      [this](R, P p, Role) { return json_response(200, route_json(store_.load(route_id_param(p[0])))); });
  add("PATCH", "/api/routes/{id}", Role::operator_,
      RouteDoc("Rename a route").takes(body_schema({{"name", {{"type", "string"}}}}, {"name"})),
      [this](R r, P p, Role) {
        const std::string id = route_id_param(p[0]);
        const json body = parse_object(r, false);
        only_fields(body, {"name"});
        return json_response(200, manifest_json(pipeline_.rename_route(id, *string_field(body, "name", true))));
      });
  add("DELETE", "/api/routes/{id}", Role::operator_, RouteDoc("Delete a route (409 while in use)"),
      [this](R, P p, Role) {
        const std::string id = route_id_param(p[0]);
        pipeline_.delete_route(id);
        return json_response(200, {{"deleted", id}});
      });
  add("GET", "/api/routes/{id}/audit", Role::observer,
      RouteDoc("The route's weak stretches before flight: blind, few objects, look-alikes, and its self-similarity")
          .query_param("profile", profile_schema())
          .error(404),
      [this](R r, P p, Role) {
        const std::string id = route_id_param(p[0]);
        const auto profile = query_value(r.query(), "profile");
        Config config;
        try {
          config = profile ? Config::named(*profile) : pipeline_.config().mission;
        } catch (const std::invalid_argument& e) {
          fail(400, "bad_request", std::string("profile: ") + e.what());
        }
        LoadedRoute loaded;
        try {
          loaded = store_.load(id);
        } catch (const StoreError& e) {
          // Damaged beyond reading: the audit says so (the operator's answer), it is no server fault.
          if (e.kind != StoreError::Kind::corrupt) throw;
          return json_response(200, unreadable_route_audit_json(id, e.what()));
        }
        return json_response(200, route_audit_json(loaded, audit_route(loaded.route, config)));
      });
  add("GET", "/api/routes/{id}/keyframes/{k}", Role::observer, RouteDoc("One keyframe: time, pose, objects"),
      [this](R, P p, Role) {
        const std::string id = route_id_param(p[0]);
        const std::int64_t k = index_param(p[1]);
        const auto loaded = store_.load(id);
        if (k >= std::int64_t(loaded.route.keyframes.size()))
          fail(404, "not_found",
               "route " + id + " has " + std::to_string(loaded.route.keyframes.size()) + " keyframes");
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
  add("GET", "/api/routes/{id}/experiences", Role::observer,
      RouteDoc("The route's kept experiences (later repeats the matcher also reads), oldest first").error(404),
      [this](R, P p, Role) {
        std::vector<std::string> problems;
        json experiences = json::array();
        for (const ExperienceInfo& e : store_.experiences(route_id_param(p[0]), &problems))
          experiences.push_back(experience_json(e));
        return json_response(200, {{"experiences", experiences}, {"problems", problems}});
      });
  add("POST", "/api/routes/{id}/experiences", Role::operator_,
      RouteDoc("Keep the last repeat of the route, finished and not kept yet, as an experience")
          .answers(201, "The experience kept")
          .error(404)
          .error(409),
      [this](R r, P p, Role) {
        only_fields(parse_object(r, true), {});
        const std::string id = route_id_param(p[0]);
        if (!store_.exists(id)) fail(404, "not_found", "no route " + id);
        return json_response(201, experience_json(pipeline_.keep_last_repeat(id)));
      });
  add("DELETE", "/api/routes/{id}/experiences/{e}", Role::operator_,
      RouteDoc("Delete one experience of a route").error(404), [this](R, P p, Role) {
        const std::string id = route_id_param(p[0]);
        store_.remove_experience(id, p[1]);
        return json_response(200, {{"deleted", p[1]}, {"route", id}});
      });
}

// The orders: teach, repeat, stop, the drone's take-off, landing and emergency, the simulator.
void Api::add_mission_routes() {
  add("POST", "/api/teach", Role::operator_,
      RouteDoc("Start teaching a route (takes off if needed)")
          .takes(body_schema(
              {{"name", {{"type", "string"}}}, {"pilot", {{"type", "string"}, {"enum", {"manual", "autopilot"}}}}},
              {"name"}))
          .answers(201, "Teaching (or taking off to teach)")
          .error(409),
      [this](R r, P, Role) {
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
          .takes(body_schema({{"route", {{"type", "string"}}},
                              {"profile", profile_schema()},
                              {"config", {{"type", "object"}}},
                              {"confirm_audit", {{"type", "boolean"}}},
                              {"keep_experience", {{"type", "boolean"}}}},
                             {"route"}))
          .error(409),
      [this](R r, P, Role) {
        const json body = parse_object(r, false);
        only_fields(body, {"route", "profile", "config", "confirm_audit", "keep_experience"});
        const std::string route = *string_field(body, "route", true, 64);
        const auto profile = string_field(body, "profile", false, 64);
        if (body.contains("config") && !body["config"].is_object())
          fail(400, "bad_request", "body.config: expected an object");
        if (body.contains("confirm_audit") && !body["confirm_audit"].is_boolean())
          fail(400, "bad_request", "body.confirm_audit: expected true or false");
        if (body.contains("keep_experience") && !body["keep_experience"].is_boolean())
          fail(400, "bad_request", "body.keep_experience: expected true or false");
        // confirm_audit false: audit first and refuse a route with a severe finding; absent (the
        // clients before the audit) or true: repeat as asked.
        json refused;
        const auto approve = [&](const semvtr::Route& taught, const Config& config) {
          const RouteAudit audit = audit_route(taught, config);
          if (!audit.severe()) return true;
          refused = to_json(audit);
          refused["route"] = route;
          refused.erase("matrix");  // the findings say what to confirm; GET .../audit has the picture
          return false;
        };
        const bool check = body.contains("confirm_audit") && !body["confirm_audit"].get<bool>();
        if (!pipeline_.repeat(route, profile, body.value("config", json::object()),
                              check ? MissionRunner::RepeatApproval(approve) : MissionRunner::RepeatApproval{},
                              body.value("keep_experience", false))) {
          json out = error_json(
              "audit_unconfirmed",
              "route " + route + " has severe audit findings: repeat with \"confirm_audit\": true to fly it anyway");
          out["audit"] = std::move(refused);
          return json_response(409, out);
        }
        return status();
      });
  const auto command = [this](std::string pattern, std::string summary, std::function<void()> action) {
    add("POST", std::move(pattern), Role::operator_, RouteDoc(std::move(summary)), [this, action](R r, P, Role) {
      only_fields(parse_object(r, true), {});
      action();
      return status();
    });
  };
  command("/api/stop", "Abort any mission to hover", [this] { pipeline_.stop_mission("stopped by the operator"); });
  command("/api/drone/takeoff", "Take off", [this] { pipeline_.takeoff(); });
  command("/api/drone/land", "Stop any mission and land", [this] { pipeline_.land(); });
  command("/api/drone/emergency", "Cut the motors at once", [this] { pipeline_.emergency(); });
  command("/api/sim/reset", "Simulator only: put the drone landed at the start of the teach path",
          [this] { pipeline_.reset_simulator(); });
}

// The streams, answered by handing the connection to their sessions.
void Api::add_stream_routes() {
  add_stream("/api/stream", true,
             RouteDoc("WebSocket upgrade: the live JSON streams and manual piloting (docs/api.md)")
                 .answers(101, "Switching protocols", ""),
             [](R, Role role) {
               return StreamHandover{StreamHandover::Session::websocket, role};
             });
  add_stream("/api/video.mjpg", false,
             RouteDoc("The camera with detections drawn, multipart MJPEG")
                 .query_param("fps", {{"type", "integer"}, {"minimum", 1}, {"maximum", 30}})
                 .answers(200, "multipart/x-mixed-replace; boundary=semvtrframe", "multipart/x-mixed-replace"),
             [](R r, Role role) {
               return StreamHandover{StreamHandover::Session::mjpeg, role, fps_param(r)};
             });
}

}  // namespace semvtr::server::detail
