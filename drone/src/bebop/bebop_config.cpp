#include <nlohmann/json.hpp>

#include "semvtr/core/json_reader.hpp"
#include "semvtr/drone/bebop/bebop_link.hpp"

namespace semvtr::bebop {
namespace {

using nlohmann::json;

constexpr Range kPort = Range::within(0, 65535);  // 0: any free port
constexpr Range kPositive = Range::above(0);
// The drone's own setting ranges; 0, within them, is refused by check(): the drone could not move.
constexpr Range kMaxTilt = Range::within(0, 35), kMaxVerticalSpeed = Range::within(0, 6),
                kMaxRotationSpeed = Range::within(0, 360);

// The fields, listed once for both directions, with the values a number may take.
template <class C, class Fn> void visit(C& c, Fn&& f) {
  f("address", c.address);
  f("discovery_port", c.discovery_port, Range::within(1, 65535));
  f("d2c_port", c.d2c_port, kPort);
  f("video", c.video);
  f("video_port", c.video_port, Range::within(0, 65534));  // RTCP takes the next one
  f("controller_name", c.controller_name);
  f("handshake_timeout_ms", c.handshake_timeout_ms, kPositive);
  f("pcmd_interval_ms", c.pcmd_interval_ms, Range::within(5, 100).because("the drone expects 25..50"));
  f("command_fresh_ms", c.command_fresh_ms);
  f("link_timeout_ms", c.link_timeout_ms, kPositive);
  f("reconnect_after_ms", c.reconnect_after_ms);
  f("reconnect_interval_ms", c.reconnect_interval_ms, kPositive);
  f("ack_timeout_ms", c.ack_timeout_ms, kPositive);
  f("ack_retries", c.ack_retries, Range::at_least(0));
  f("ping_interval_ms", c.ping_interval_ms, kPositive);
  f("max_tilt_deg", c.max_tilt_deg, kMaxTilt);
  f("max_vertical_speed_mps", c.max_vertical_speed_mps, kMaxVerticalSpeed);
  f("max_rotation_speed_dps", c.max_rotation_speed_dps, kMaxRotationSpeed);
  f("max_speed_mps", c.max_speed_mps, kPositive);
  f("airframe_drag_per_s", c.airframe_drag_per_s, kPositive);
  f("speed_loop", c.speed_loop.enabled);
  f("speed_gain_per_s", c.speed_loop.gain_per_s, Range::at_least(0));
  f("speed_integral_per_s2", c.speed_loop.integral_per_s2, Range::at_least(0));
  f("speed_stale_ms", c.speed_loop.stale_ms, kPositive);
  f("camera_tilt_deg", c.camera_tilt_deg);
  f("camera_pan_deg", c.camera_pan_deg);
  f("low_battery_percent", c.low_battery_percent);
  f("camera_width_px", c.camera_width_px, kPositive);
  f("camera_height_px", c.camera_height_px, kPositive);
}

void check(const JsonReader& r, const BebopConfig& c) {
  r.check(c.command_fresh_ms > c.pcmd_interval_ms, "command_fresh_ms", "must exceed pcmd_interval_ms");
  r.check(c.reconnect_after_ms >= c.link_timeout_ms, "reconnect_after_ms",
          "must be at least link_timeout_ms (the link is lost first, then shakes hands again)");
  r.check(c.max_tilt_deg > 0, "max_tilt_deg", "must be > 0");
  r.check(c.max_vertical_speed_mps > 0, "max_vertical_speed_mps", "must be > 0");
  r.check(c.max_rotation_speed_dps > 0, "max_rotation_speed_dps", "must be > 0");
}

}  // namespace

BebopConfig bebop_config_from_json(const json& j) {
  const JsonReader r(j, "bebop");
  r.object();
  BebopConfig c;
  visit(c, [&](const char* key, auto& field, const auto&... how) { r.read(key, field, how...); });
  r.reject_unknown();
  check(r, c);
  return c;
}

json to_json(const BebopConfig& config) {
  json out = json::object();
  visit(config, [&](const char* key, const auto& field, const auto&...) { out[key] = field; });
  return out;
}

}  // namespace semvtr::bebop
