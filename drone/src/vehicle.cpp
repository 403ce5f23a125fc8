#include "semvtr/drone/vehicle.hpp"

namespace semvtr {

std::string_view to_string(FlyingState state) {
  switch (state) {
    case FlyingState::landed:
      return "landed";
    case FlyingState::takingoff:
      return "takingoff";
    case FlyingState::hovering:
      return "hovering";
    case FlyingState::flying:
      return "flying";
    case FlyingState::landing:
      return "landing";
    case FlyingState::emergency:
      return "emergency";
    case FlyingState::unknown:
      return "unknown";
  }
  return "unknown";
}

std::string_view to_string(LinkState state) {
  switch (state) {
    case LinkState::connecting:
      return "connecting";
    case LinkState::connected:
      return "connected";
    case LinkState::lost:
      return "lost";
    case LinkState::reconnecting:
      return "reconnecting";
  }
  return "lost";
}

VehicleState own_state(const Telemetry& telemetry, std::optional<Pose> T_world_body) {
  VehicleState v;
  v.T_world_body = T_world_body;
  if (!telemetry.link_ok()) return v;
  v.heading_rad = telemetry.yaw_rad;
  v.altitude_m = telemetry.altitude_m;
  v.v_world = WorldVelocity{telemetry.speed_x_mps, telemetry.speed_y_mps};
  return v;
}

}  // namespace semvtr
