#include "semvtr/storage/flight.hpp"

#include <cstdio>

#include "semvtr/storage/store_error.hpp"

namespace semvtr {
namespace {

using nlohmann::json;
using Fields = std::vector<std::pair<std::string, std::string>>;

std::string exact(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

void add(Fields& out, const std::string& name, double v) { out.emplace_back(name, exact(v)); }
void add(Fields& out, const std::string& name, std::string v) { out.emplace_back(name, std::move(v)); }
void add(Fields& out, const std::string& name, bool v) { out.emplace_back(name, v ? "true" : "false"); }
void add(Fields& out, const std::string& name, int v) { out.emplace_back(name, std::to_string(v)); }

void add(Fields& out, const std::string& name, const VelocityCommand& c) {
  add(out, name + ".forward", c.forward), add(out, name + ".lateral", c.lateral);
  add(out, name + ".vertical", c.vertical), add(out, name + ".yaw_rate", c.yaw_rate);
}

void add_match(Fields& out, const std::optional<MatchResult>& m) {
  add(out, "match", m.has_value());
  if (!m) return;
  add(out, "match.localized", m->localized), add(out, "match.index", m->index.value);
  add(out, "match.velocity", m->velocity), add(out, "match.score", m->score);
  add(out, "match.sequence_score", m->sequence_score), add(out, "match.margin", m->margin);
  add(out, "match.prior_applied", m->prior_applied), add(out, "match.local", m->local);
  add(out, "match.observations", m->observations);
}

void add_control(Fields& out, const ControlOutput& c) {
  add(out, "control.command", c.command);
  add(out, "control.theta_funnel", c.theta_funnel), add(out, "control.theta_virtual", c.theta_virtual);
  add(out, "control.theta_total", c.theta_total), add(out, "control.vertical_error", c.vertical_error);
  add(out, "control.lateral.valid", c.lateral.valid), add(out, "control.lateral.right_m", c.lateral.right_m);
  add(out, "control.lateral.objects", c.lateral.objects);
  add(out, "control.funnel_keyframes", c.funnel_keyframes), add(out, "control.localized", c.localized);
  add(out, "explanation.size", static_cast<int>(c.explanation.size()));
  for (std::size_t i = 0; i < c.explanation.size(); ++i) {
    const ObjectContribution& o = c.explanation[i];
    const std::string at = "explanation[" + std::to_string(i) + "].";
    add(out, at + "current", o.current), add(out, at + "keyframe", o.keyframe), add(out, at + "taught", o.taught);
    add(out, at + "theta", o.theta), add(out, at + "vertical", o.vertical), add(out, at + "offset", o.offset);
  }
}

void add_keyframe(Fields& out, const std::optional<Keyframe>& k) {
  add(out, "keyframe", k.has_value());
  if (!k) return;
  add(out, "keyframe.timestamp_s", k->timestamp_s);
  add(out, "keyframe.objects", static_cast<int>(k->scene.objects.size()));
  for (std::size_t i = 0; i < k->scene.objects.size(); ++i) {
    const Detection& d = k->scene.objects[i];
    const std::string at = "keyframe.objects[" + std::to_string(i) + "].";
    add(out, at + "class_id", d.class_id), add(out, at + "confidence", double{d.confidence});
    add(out, at + "box", exact(d.box.x1) + " " + exact(d.box.y1) + " " + exact(d.box.x2) + " " + exact(d.box.y2));
  }
}

json command_json(const VelocityCommand& c) {
  return {{"forward", c.forward}, {"lateral", c.lateral}, {"vertical", c.vertical}, {"yaw_rate", c.yaw_rate}};
}

json detection_json(const Detection& d) {
  return {{"class_id", d.class_id},
          {"class", d.class_name},
          {"confidence", d.confidence},
          {"box", {d.box.x1, d.box.y1, d.box.x2, d.box.y2}}};
}

json vehicle_json(const VehicleState& v) {
  json j = json::object();
  if (v.T_world_body)
    j["pose"] = {
        {"x", v.T_world_body->x}, {"y", v.T_world_body->y}, {"z", v.T_world_body->z}, {"yaw", v.T_world_body->yaw}};
  if (v.heading_rad) j["heading_rad"] = *v.heading_rad;
  if (v.altitude_m) j["altitude_m"] = *v.altitude_m;
  if (v.v_world) j["v_world"] = {{"x", v.v_world->x}, {"y", v.v_world->y}};
  return j;
}

void add_repeat_json(json& j, const RepeatStep& r) {
  j["localized"] = r.localized;
  j["observation"] = r.observation;
  if (r.keyframe) j["keyframe"] = r.keyframe->value;
  if (r.match)
    j["match"] = {{"index", r.match->index.value},
                  {"score", r.match->score},
                  {"velocity", r.match->velocity},
                  {"margin", std::min(r.match->margin, 1e9)},
                  {"localized", r.match->localized}};
  if (r.end_scale) j["end_scale"] = *r.end_scale;
  if (!r.event.empty()) j["event"] = r.event;
  json& explanation = j["explanation"] = json::array();
  for (const ObjectContribution& o : r.control.explanation)
    explanation.push_back({{"current", o.current},
                           {"taught", o.taught},
                           {"theta", o.theta},
                           {"vertical", o.vertical},
                           {"offset", o.offset}});
  j["theta_funnel"] = r.control.theta_funnel;
  j["theta_virtual"] = r.control.theta_virtual;
}

}  // namespace

std::string_view to_string(FlightKind kind) { return kind == FlightKind::teach ? "teach" : "repeat"; }

Fields decision_fields(const Mission::Step& step) {
  Fields out;
  add(out, "state", std::string(to_string(step.state)));
  add(out, "command", step.command);
  add_keyframe(out, step.keyframe);
  add(out, "repeat", step.repeat.has_value());
  if (!step.repeat) return out;
  const RepeatStep& r = *step.repeat;
  add(out, "repeat.state", std::string(to_string(r.state)));
  add(out, "repeat.command", r.command);
  add(out, "repeat.observation", r.observation), add(out, "repeat.localized", r.localized);
  add(out, "repeat.keyframe", r.keyframe ? std::to_string(r.keyframe->value) : "none");
  add_match(out, r.match);
  add(out, "end_scale", r.end_scale ? exact(*r.end_scale) : "none");
  add(out, "event", r.event);
  add_control(out, r.control);
  return out;
}

json to_json(const FlightHeader& h) {
  return {{"kind", to_string(h.kind)},
          {"route_id", h.route_id},
          {"route_name", h.route_name},
          {"config", h.config},
          {"camera", {{"width_px", h.camera.width_px}, {"height_px", h.camera.height_px}}},
          {"started_utc", h.started_utc},
          {"software_version", h.software_version},
          {"metadata", h.metadata}};
}

FlightHeader flight_header_from_json(const json& j) {
  try {
    FlightHeader h;
    const std::string kind = j.at("kind").get<std::string>();
    if (kind != "teach" && kind != "repeat")
      throw StoreError(StoreError::Kind::corrupt, "unknown flight kind \"" + kind + "\"");
    h.kind = kind == "teach" ? FlightKind::teach : FlightKind::repeat;
    h.route_id = j.at("route_id").get<std::string>();
    h.route_name = j.at("route_name").get<std::string>();
    h.config = j.at("config");
    h.camera = {j.at("camera").at("width_px").get<int>(), j.at("camera").at("height_px").get<int>()};
    h.started_utc = j.at("started_utc").get<std::string>();
    h.software_version = j.at("software_version").get<std::string>();
    h.metadata = j.value("metadata", json::object());
    return h;
  } catch (const json::exception& e) {
    throw StoreError(StoreError::Kind::corrupt, std::string("flight header: ") + e.what());
  }
}

json to_json(const FlightTick& tick) {
  json j = {{"index", tick.index},
            {"t_s", tick.t_s},
            {"state", to_string(tick.step.state)},
            {"command", command_json(tick.step.command)},
            {"vehicle", vehicle_json(tick.vehicle)}};
  json& detections = j["detections"] = json::array();
  for (const Detection& d : tick.detections) detections.push_back(detection_json(d));
  if (tick.step.keyframe) j["keyframe_recorded"] = true;
  if (tick.step.repeat) add_repeat_json(j, *tick.step.repeat);
  return j;
}

}  // namespace semvtr
