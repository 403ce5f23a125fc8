#include "detail/wire_codec.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "semvtr/core/similarity.hpp"

namespace semvtr::server::detail {

using nlohmann::json;

std::string dump(const json& j, int indent) { return j.dump(indent, ' ', false, json::error_handler_t::replace); }

double unix_now() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

// Finite numbers only: JSON has no infinity (a margin with no competitor is null).
static json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// The id of the route's experience e (MatchResult::experience), null for the teach.
static json experience_id(const Route& route, int e) {
  return e >= 0 && std::size_t(e) < route.experiences.size() ? json(route.experiences[std::size_t(e)].id)
                                                             : json(nullptr);
}

json box_json(const Box& b) { return json::array({b.x1, b.y1, b.x2, b.y2}); }

json object_json(const Detection& d) {
  return {
      {"class_id", d.class_id}, {"class_name", d.class_name}, {"box", box_json(d.box)}, {"confidence", d.confidence}};
}

json objects_json(const std::vector<Detection>& objects) {
  json out = json::array();
  for (const auto& o : objects) out.push_back(object_json(o));
  return out;
}

json pose_json(const std::optional<Pose>& p) {
  if (!p) return nullptr;
  return {{"x", p->x}, {"y", p->y}, {"z", p->z}, {"yaw", p->yaw}};
}

json command_json(const VelocityCommand& c) {
  return {{"forward", c.forward}, {"lateral", c.lateral}, {"vertical", c.vertical}, {"yaw_rate", c.yaw_rate}};
}

json camera_json(const CameraSize& c) { return {{"width_px", c.width_px}, {"height_px", c.height_px}}; }

json telemetry_json(const Telemetry& t) {
  return {{"flying_state", std::string(to_string(t.flying_state))},
          {"battery_percent", t.battery_percent ? number(*t.battery_percent) : json(nullptr)},
          {"altitude_m", number(t.altitude_m)},
          {"roll_rad", number(t.roll_rad)},
          {"pitch_rad", number(t.pitch_rad)},
          {"yaw_rad", number(t.yaw_rad)},
          {"speed_x_mps", number(t.speed_x_mps)},
          {"speed_y_mps", number(t.speed_y_mps)},
          {"speed_z_mps", number(t.speed_z_mps)},
          {"link_ok", t.link_ok()},
          {"link", std::string(to_string(t.link))},
          {"alerts", t.alerts}};
}

json detector_stats_json(const DetectorStats& s) {
  return {{"rate_hz", number(s.rate_hz)},
          {"latency_ms", number(s.latency_ms)},
          {"last_latency_ms", number(s.last_latency_ms)},
          {"submitted", s.submitted},
          {"detected", s.detected},
          {"skipped", s.skipped},
          {"failed", s.failed},
          {"last_error", s.last_error}};
}

json experience_json(const ExperienceInfo& e) {
  return {{"id", e.id},
          {"created_utc", e.created_utc},
          {"conditions", e.conditions},
          {"keyframe_count", e.keyframe_count},
          {"matched_keyframes", e.matched_keyframes},
          {"repeats", e.repeats},
          {"wins", e.wins}};
}

json manifest_json(const RouteManifest& m) {
  return {{"id", m.id},
          {"name", m.name},
          {"created_utc", m.created_utc},
          {"keyframe_count", m.keyframe_count},
          {"camera", camera_json(m.camera)},
          {"metadata", m.metadata.is_object() ? m.metadata : json::object()}};
}

json keyframe_json(const Keyframe& k, std::int64_t index) {
  return {{"index", index},
          {"timestamp_s", k.timestamp_s},
          {"pose", pose_json(k.T_world_body)},
          {"objects", objects_json(k.scene.objects)}};
}

json world_json(const World& w) {
  json out = to_json(w);
  for (std::size_t i = 0; i < w.objects.size(); ++i) out["objects"][i]["class_id"] = w.objects[i].class_id;
  return out;
}

namespace {
// What loading skipped: "torn_tail" and "damaged", absent when nothing was.
void add_damage(json& out, const LoadedRoute& loaded) {
  if (loaded.torn_tail) out["torn_tail"] = *loaded.torn_tail;
  for (const DamagedRange& d : loaded.damaged)
    out["damaged"].push_back({{"offset", d.offset},
                              {"size", d.size},
                              {"first_record", d.first_record},
                              {"records_lost", d.records_lost},
                              {"message", d.message}});
}
}  // namespace

json route_json(const LoadedRoute& loaded) {
  json out = manifest_json(loaded.manifest);
  out["config"] = loaded.manifest.config;
  out["keyframes"] = json::array();
  for (std::size_t k = 0; k < loaded.route.keyframes.size(); ++k)
    out["keyframes"].push_back(keyframe_json(loaded.route.keyframes[k], std::int64_t(k)));
  add_damage(out, loaded);
  return out;
}

json route_audit_json(const LoadedRoute& loaded, const RouteAudit& audit) {
  json out = to_json(audit);
  out["route"] = loaded.manifest.id;
  out["readable"] = true;
  add_damage(out, loaded);
  return out;
}

json unreadable_route_audit_json(const std::string& id, const std::string& why) {
  return {{"route", id},
          {"readable", false},
          {"keyframes", 0},
          {"worst", "severe"},
          {"matrix", nullptr},
          {"findings", json::array({{{"kind", "unreadable"},
                                     {"severity", "severe"},
                                     {"keyframes", nullptr},
                                     {"what", why},
                                     {"action", "teach the route again: its files cannot be read"}}})}};
}

json error_json(std::string_view code, std::string_view message) {
  return {{"error", {{"code", code}, {"message", message}}}};
}

json message(const char* type, json body) {
  json out = {{"type", type}, {"t", unix_now()}};
  for (auto& [key, value] : body.items()) out[key] = std::move(value);
  return out;
}

json hello_json(std::string_view role, const std::string& version, const std::string& drone, bool simulator,
                const CameraSize& camera, std::chrono::milliseconds deadman) {
  return message("hello", {{"role", role},
                           {"version", version},
                           {"drone", drone},
                           {"simulator", simulator},
                           {"camera", camera_json(camera)},
                           {"deadman_ms", deadman.count()}});
}

json pong_json(const json& id) { return message("pong", {{"id", id}}); }

std::string stream_error(std::string_view code, std::string_view message) {
  return dump(detail::message("error", {{"code", code}, {"message", message}}));
}

static json detector_json(const std::optional<DetectorStats>& detector) {
  return detector ? detector_stats_json(*detector) : json(nullptr);
}

static json mission_json(const MissionSnapshot& s) {
  json mission = {{"state", std::string(to_string(s.state))},
                  {"reason", s.reason},
                  {"pilot", std::string(to_string(s.pilot))},
                  {"starting", s.starting ? json(*s.starting) : json(nullptr)},
                  {"route", nullptr},
                  {"keyframe", nullptr},
                  {"score", nullptr},
                  {"localized", s.localized},
                  {"progress", nullptr},
                  {"elapsed_s", nullptr},
                  {"experience_to_keep", s.experience_to_keep}};
  if (s.route)
    mission["route"] = {{"id", s.route->id},
                        {"name", s.route->name},
                        {"keyframe_count", s.route->keyframe_count},
                        {"keyframes_queued", s.keyframes_queued},
                        {"complete", s.route->complete}};
  if (s.elapsed_s) mission["elapsed_s"] = *s.elapsed_s;
  if (s.keyframe) mission["keyframe"] = *s.keyframe;
  if (s.score) mission["score"] = *s.score;
  if (s.progress) mission["progress"] = *s.progress;
  return mission;
}

json status_json(const MissionSnapshot& s, const std::optional<DetectorStats>& detector) {
  json drone = telemetry_json(s.telemetry);
  drone["description"] = s.description;
  drone["simulator"] = s.simulator;
  drone["pose"] = pose_json(s.pose);
  return {{"mission", mission_json(s)},
          {"drone", drone},
          {"camera", camera_json(s.camera)},
          {"detector", detector_json(detector)}};
}

json telemetry_message_json(const Telemetry& telemetry, const std::optional<DetectorStats>& detector) {
  json body = telemetry_json(telemetry);
  body["detector"] = detector_json(detector);
  return body;
}

json pose_message_json(const Pose& pose, double frame_t) {
  json out = pose_json(pose);
  out["frame_t"] = frame_t;
  return out;
}

json log_json(const std::string& level, const std::string& message) { return {{"level", level}, {"message", message}}; }

json routes_changed_json(std::string_view change, const std::string& route_id) {
  return {{"change", change}, {"route", route_id}};
}

json control_json(std::string_view source, const VelocityCommand& command, const ControlOutput* c) {
  json control = {{"source", std::string(source)},
                  {"command", command_json(command)},
                  {"theta_funnel", 0},
                  {"theta_virtual", 0},
                  {"theta_total", 0},
                  {"vertical_error", 0},
                  {"funnel_keyframes", 0},
                  {"localized", false},
                  {"explanation", json::array()}};
  if (!c) return control;
  control["theta_funnel"] = c->theta_funnel;
  control["theta_virtual"] = c->theta_virtual;
  control["theta_total"] = c->theta_total;
  control["vertical_error"] = c->vertical_error;
  control["funnel_keyframes"] = c->funnel_keyframes;
  control["localized"] = c->localized;
  for (const auto& e : c->explanation)
    control["explanation"].push_back({{"current", e.current},
                                      {"keyframe", e.keyframe},
                                      {"taught", e.taught},
                                      {"theta", e.theta},
                                      {"vertical", e.vertical}});
  return control;
}

// The scene filter's rule, per detection, so the console can grey out what is ignored.
static bool kept(const Detection& d, const FilterConfig& filter) {
  return d.confidence >= filter.min_confidence && std::find(filter.ignore_classes.begin(), filter.ignore_classes.end(),
                                                            d.class_name) == filter.ignore_classes.end();
}

json detections_json(double frame_t, const CameraSize& camera, const std::vector<Detection>& detections,
                     const FilterConfig& filter) {
  json objects = json::array();
  for (const auto& d : detections) {
    json o = object_json(d);
    o["kept"] = kept(d, filter);
    objects.push_back(std::move(o));
  }
  return {{"frame_t", frame_t}, {"camera", camera_json(camera)}, {"objects", objects}};
}

json match_json(const RepeatStep& r, const Route& route, const std::string& route_id,
                const SimilarityConfig& similarity) {
  json out = {{"route", route_id},
              {"route_size", route.size()},
              {"localized", r.localized},
              {"keyframe", nullptr},
              {"current", objects_json(r.scene.objects)},
              {"taught", json::array()},
              {"pairs", json::array()},
              {"thumbnail", nullptr},
              {"score", 0},
              {"sequence_score", 0},
              {"margin", nullptr},
              {"velocity", 0},
              {"local", false},
              {"prior_applied", false},
              {"experience", nullptr}};
  if (r.match) {
    out["experience"] = experience_id(route, r.match->experience);
    out["score"] = r.match->score;
    out["sequence_score"] = r.match->sequence_score;
    out["margin"] = number(r.match->margin);
    out["velocity"] = r.match->velocity;
    out["local"] = r.match->local;
    out["prior_applied"] = r.match->prior_applied;
  }
  const auto k = r.keyframe ? std::optional(*r.keyframe) : (r.match ? std::optional(r.match->index) : std::nullopt);
  if (k && k->value >= 0 && std::size_t(k->value) < route.size()) {
    const Scene& taught = route.at(*k).scene;
    out["keyframe"] = k->value;
    out["taught"] = objects_json(taught.objects);
    out["thumbnail"] = "/api/routes/" + route_id + "/keyframes/" + std::to_string(k->value) + "/thumbnail.jpg";
    for (const auto& p : match_scenes(r.scene, taught, similarity).pairs)
      out["pairs"].push_back({{"current", p.current}, {"taught", p.taught}, {"score", p.score}});
  }
  return out;
}

json heatmap_json(const HeatmapWindow& h, const Route& route) {
  return heatmap_json(h, route.size(), h.best ? experience_id(route, h.best->experience) : json());
}

json heatmap_json(const HeatmapWindow& h, std::size_t route_size, const json& experience) {
  std::vector<int> values(h.values.size());
  std::transform(h.values.begin(), h.values.end(), values.begin(),
                 [](float v) { return int(std::lround(std::clamp(v, 0.0f, 1.0f) * 255)); });
  json out = {{"route_size", route_size},
              {"first_keyframe", h.first_keyframe},
              {"rows", h.rows},
              {"cols", h.cols},
              {"bin", h.bin},
              {"scale", 255},
              {"values", values},
              {"best", nullptr},
              {"prior", {{"active", h.prior.active}, {"center", h.prior.center}, {"sigma", h.prior.sigma}}}};
  if (h.best)
    out["best"] = {{"keyframe", h.best->index.value},
                   {"velocity", h.best->velocity},
                   {"score", h.best->score},
                   {"localized", h.best->localized},
                   {"experience", experience}};
  return out;
}

json teach_metadata_json(const Route& route, Pilot pilot, const std::string& why, const std::string& world,
                         double length_m, const std::vector<BlindStretch>& blind) {
  json metadata = {{"pilot", std::string(to_string(pilot))}, {"end", why}};
  if (!world.empty()) metadata["world"] = world;
  if (!route.keyframes.empty()) metadata["duration_s"] = route.keyframes.back().timestamp_s;
  if (length_m > 0) metadata["length_m"] = length_m;
  if (!blind.empty()) metadata["blind_stretches"] = json::array();
  for (const auto& b : blind)
    metadata["blind_stretches"].push_back({{"after_keyframe", b.after.value}, {"from_s", b.from_s}, {"to_s", b.to_s}});
  return metadata;
}

}  // namespace semvtr::server::detail
