#include "detail/json_codec.hpp"

#include <chrono>
#include <cmath>
#include <ctime>

namespace semvtr::server::detail {

using nlohmann::json;

std::string dump(const json& j, int indent) {
  return j.dump(indent, ' ', false, json::error_handler_t::replace);
}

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

json box_json(const Box& b) { return json::array({b.x1, b.y1, b.x2, b.y2}); }

json object_json(const Detection& d) {
  return {{"class_id", d.class_id}, {"class_name", d.class_name}, {"box", box_json(d.box)},
          {"confidence", d.confidence}};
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
  return {{"forward", c.forward}, {"lateral", c.lateral}, {"vertical", c.vertical},
          {"yaw_rate", c.yaw_rate}};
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

static json point(const Point2& p) { return json::array({p.x, p.y}); }

json world_json(const World& w) {
  json walls = json::array(), objects = json::array(), path = json::array();
  for (const auto& wall : w.walls)
    walls.push_back({{"id", wall.id}, {"from", point(wall.from)}, {"to", point(wall.to)},
                     {"height_m", wall.height_m}});
  for (const auto& o : w.objects)
    objects.push_back({{"id", o.id},
                       {"class", o.class_name},
                       {"class_id", o.class_id},
                       {"position", json::array({o.position.x, o.position.y, o.position.z})},
                       {"size", json::array({o.size.x, o.size.y, o.size.z})},
                       {"yaw_deg", o.yaw_deg}});
  for (const auto& p : w.teach.path) path.push_back(point(p));
  return {{"name", w.name},
          {"description", w.description},
          {"arena",
           {{"min", point(w.arena.min)}, {"max", point(w.arena.max)}, {"ceiling_m", w.arena.ceiling_m}}},
          {"walls", walls},
          {"objects", objects},
          {"teach",
           {{"path", path},
            {"altitude_m", w.teach.altitude_m},
            {"speed_mps", w.teach.speed_mps},
            {"corner_radius_m", w.teach.corner_radius_m}}},
          {"repeat",
           {{"start_radius_m", w.repeat.start_radius_m},
            {"success_radius_m", w.repeat.success_radius_m}}}};
}

json message(const char* type, json body) {
  json out = {{"type", type}, {"t", unix_now()}};
  for (auto& [key, value] : body.items()) out[key] = std::move(value);
  return out;
}

}  // namespace semvtr::server::detail
