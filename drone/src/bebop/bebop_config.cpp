#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "semvtr/drone/bebop/bebop_link.hpp"

namespace semvtr::bebop {
namespace {

using nlohmann::json;

// The fields, listed once for both directions.
template <class C, class Fn> void visit(C& c, Fn&& f) {
  f("address", c.address);
  f("discovery_port", c.discovery_port);
  f("d2c_port", c.d2c_port);
  f("video", c.video);
  f("video_port", c.video_port);
  f("controller_name", c.controller_name);
  f("handshake_timeout_ms", c.handshake_timeout_ms);
  f("pcmd_interval_ms", c.pcmd_interval_ms);
  f("command_fresh_ms", c.command_fresh_ms);
  f("link_timeout_ms", c.link_timeout_ms);
  f("reconnect_after_ms", c.reconnect_after_ms);
  f("reconnect_interval_ms", c.reconnect_interval_ms);
  f("ack_timeout_ms", c.ack_timeout_ms);
  f("ack_retries", c.ack_retries);
  f("ping_interval_ms", c.ping_interval_ms);
  f("max_tilt_deg", c.max_tilt_deg);
  f("max_vertical_speed_mps", c.max_vertical_speed_mps);
  f("max_rotation_speed_dps", c.max_rotation_speed_dps);
  f("camera_tilt_deg", c.camera_tilt_deg);
  f("camera_pan_deg", c.camera_pan_deg);
  f("low_battery_percent", c.low_battery_percent);
  f("camera_width_px", c.camera_width_px);
  f("camera_height_px", c.camera_height_px);
}

[[noreturn]] void bad(const std::string& key, const std::string& what) {
  throw std::invalid_argument("configuration key 'bebop." + key + "': " + what);
}

void read(const json& j, const std::string& key, std::string& out) {
  if (!j.is_string()) bad(key, "expected a string, got " + j.dump());
  out = j.get<std::string>();
}
void read(const json& j, const std::string& key, bool& out) {
  if (!j.is_boolean()) bad(key, "expected true or false, got " + j.dump());
  out = j.get<bool>();
}
void read(const json& j, const std::string& key, int& out) {
  if (!j.is_number_integer()) bad(key, "expected an integer, got " + j.dump());
  out = j.get<int>();
}
void read(const json& j, const std::string& key, double& out) {
  if (!j.is_number()) bad(key, "expected a number, got " + j.dump());
  out = j.get<double>();
}

void check(const BebopConfig& c) {
  const auto need = [](bool ok, const char* key, const char* what) {
    if (!ok) bad(key, what);
  };
  const auto port = [](int p) { return p >= 0 && p <= 65535; };
  need(c.discovery_port >= 1 && c.discovery_port <= 65535, "discovery_port", "must be 1..65535");
  need(port(c.d2c_port), "d2c_port", "must be 0..65535");
  need(port(c.video_port) && c.video_port != 65535, "video_port", "must be 0..65534");
  need(c.handshake_timeout_ms > 0, "handshake_timeout_ms", "must be > 0");
  need(c.pcmd_interval_ms >= 5 && c.pcmd_interval_ms <= 100, "pcmd_interval_ms",
       "must be 5..100 (the drone expects 25..50)");
  need(c.command_fresh_ms > c.pcmd_interval_ms, "command_fresh_ms", "must exceed pcmd_interval_ms");
  need(c.link_timeout_ms > 0, "link_timeout_ms", "must be > 0");
  need(c.reconnect_after_ms >= c.link_timeout_ms, "reconnect_after_ms",
       "must be at least link_timeout_ms (the link is lost first, then shakes hands again)");
  need(c.reconnect_interval_ms > 0, "reconnect_interval_ms", "must be > 0");
  need(c.ack_timeout_ms > 0, "ack_timeout_ms", "must be > 0");
  need(c.ack_retries >= 0, "ack_retries", "must be >= 0");
  need(c.ping_interval_ms > 0, "ping_interval_ms", "must be > 0");
  need(c.max_tilt_deg > 0 && c.max_tilt_deg <= 35, "max_tilt_deg", "must be within 0..35");
  need(c.max_vertical_speed_mps > 0 && c.max_vertical_speed_mps <= 6, "max_vertical_speed_mps",
       "must be within 0..6");
  need(c.max_rotation_speed_dps > 0 && c.max_rotation_speed_dps <= 360, "max_rotation_speed_dps",
       "must be within 0..360");
  need(c.camera_width_px > 0 && c.camera_height_px > 0, "camera_width_px", "must be > 0");
}

}  // namespace

BebopConfig bebop_config_from_json(const json& j) {
  if (!j.is_object()) throw std::invalid_argument("bebop configuration must be a JSON object");
  BebopConfig c;
  std::set<std::string> known;
  visit(c, [&](const char* key, auto& field) {
    known.insert(key);
    if (auto it = j.find(key); it != j.end()) read(*it, key, field);
  });
  for (const auto& [key, _] : j.items())
    if (!known.count(key)) bad(key, "unknown key");
  check(c);
  return c;
}

json to_json(const BebopConfig& config) {
  BebopConfig c = config;
  json out = json::object();
  visit(c, [&](const char* key, auto& field) { out[key] = field; });
  return out;
}

}  // namespace semvtr::bebop
