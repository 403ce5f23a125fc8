// World -> JSON, the inverse of parse_world (world.cpp).

#include <nlohmann/json.hpp>

#include "semvtr/drone/world.hpp"

namespace semvtr {
namespace {

using nlohmann::json;

json xy(const Point2& p) { return json::array({p.x, p.y}); }
json xyz(const Point3& p) { return json::array({p.x, p.y, p.z}); }

json walls_json(const std::vector<Wall>& walls) {
  json out = json::array();
  for (const auto& w : walls)
    out.push_back({{"id", w.id}, {"from", xy(w.from)}, {"to", xy(w.to)}, {"height_m", w.height_m}});
  return out;
}

json objects_json(const std::vector<WorldObject>& objects) {
  json out = json::array();
  for (const auto& o : objects) {
    out.push_back({{"id", o.id},
                   {"class", o.class_name},
                   {"position", xyz(o.position)},
                   {"size", xyz(o.size)},
                   {"yaw_deg", o.yaw_deg},
                   {"detectability", o.detectability}});
    if (o.appearance)
      out.back()["appearance"] = {{"image", o.appearance->image},
                                  {"facing", o.appearance->facing == Appearance::Facing::yaw ? "yaw" : "camera"}};
  }
  return out;
}

json lighting_json(const Lighting& l) {
  json spots = json::array();
  for (const auto& s : l.spots)
    spots.push_back({{"position", xy(s.position)}, {"radius_m", s.radius_m}, {"gain", s.gain}});
  return {{"exposure", l.exposure}, {"tint", l.tint}, {"spots", spots}, {"noise_sigma", l.noise_sigma}};
}

json detector_json(const DetectorModel& d) {
  json out = {{"rate_hz", d.rate_hz},
              {"recall", d.recall},
              {"min_box_px", d.min_box_px},
              {"min_visible_fraction", d.min_visible_fraction},
              {"bbox_sigma", d.bbox_sigma},
              {"confidence", {{"mean", d.confidence.mean}, {"sigma", d.confidence.sigma}}},
              {"false_positives_per_frame", d.false_positives_per_frame}};
  if (!d.confusions.empty()) {
    json list = json::array();
    for (const auto& c : d.confusions) list.push_back({{"from", c.from}, {"to", c.to}, {"p", c.p}});
    out["confusions"] = list;
  }
  if (!d.class_recall.empty()) out["class_recall"] = d.class_recall;
  return out;
}

json teach_json(const TeachSpec& t) {
  json path = json::array();
  for (const auto& p : t.path) path.push_back(xy(p));
  return {
      {"path", path}, {"altitude_m", t.altitude_m}, {"speed_mps", t.speed_mps}, {"corner_radius_m", t.corner_radius_m}};
}

}  // namespace

json to_json(const World& w) {
  const auto& c = w.camera;
  const auto& v = w.vehicle;
  const auto& r = w.repeat;
  json out = {{"format", w.format.empty() ? "semvtr-world/1" : w.format},
              {"name", w.name},
              {"description", w.description},
              {"arena", {{"min", xy(w.arena.min)}, {"max", xy(w.arena.max)}, {"ceiling_m", w.arena.ceiling_m}}},
              {"walls", walls_json(w.walls)},
              {"objects", objects_json(w.objects)},
              {"camera",
               {{"width_px", c.width_px},
                {"height_px", c.height_px},
                {"hfov_deg", c.hfov_deg},
                {"pitch_deg", c.pitch_deg},
                {"fps", c.fps}}},
              {"detector", detector_json(w.detector)},
              {"vehicle",
               {{"max_speed_mps", v.max_speed_mps},
                {"max_yaw_rate_dps", v.max_yaw_rate_dps},
                {"response_time_s", v.response_time_s},
                {"drift_sigma_mps", v.drift_sigma_mps},
                {"radius_m", v.radius_m}}},
              {"teach", teach_json(w.teach)},
              {"repeat",
               {{"start_radius_m", r.start_radius_m},
                {"altitudes_m", r.altitudes_m},
                {"random_heading", r.random_heading},
                {"success_radius_m", r.success_radius_m},
                {"time_limit_factor", r.time_limit_factor}}}};
  if (w.render.lighting) out["render"] = {{"lighting", lighting_json(*w.render.lighting)}};
  out["camera"]["latency_ms"] = c.latency_ms;
  return out;
}

}  // namespace semvtr
