#pragma once
// What the Bebop tells its controller, decoded from its events into one state value.
//
// Frames: the Bebop reports speed in NED (x north, y east, z down) and yaw clockwise from north;
// Telemetry uses semvtr's world frame (x east, y north, z up, yaw counter-clockwise from east),
// so speed_x = east, speed_y = north, speed_z = -down and yaw = pi/2 - bebop_yaw (wrapped to
// -pi..pi). Roll and pitch are passed through (radians, + = right wing down / nose down).
// The fact sheet notes bebop_autonomy reads SpeedChanged as East-South-Down: verify on hardware.

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "semvtr/drone/bebop/messages.hpp"
#include "semvtr/drone/vehicle.hpp"

namespace semvtr::bebop {

// A setting as the drone reports it after AllSettings or a change.
struct SettingRange {
  float current = 0, min = 0, max = 0;
  bool operator==(const SettingRange&) const = default;
};

struct DroneState {
  Telemetry telemetry;                         // link_ok and alerts are filled in by the link, not here
  std::optional<FlyingStateCode> flying_code;  // none until the drone reports it
  AlertCode alert = AlertCode::none;
  std::optional<SettingRange> max_tilt_deg, max_vertical_speed_mps, max_rotation_speed_dps;
  std::optional<VideoStateCode> video;
  std::optional<float> camera_hfov_deg;
  std::string software_version, hardware_version;
  bool all_settings_received = false, all_states_received = false;
  // The drone reported CameraState.defaultCameraOrientationV2 (with AllStates): it reads
  // Camera.OrientationV2; otherwise only the V1 Orientation (libARController's rule).
  bool camera_orientation_v2 = false;
  bool drone_disconnected = false;  // the drone announced it is going away (off button, reset)
  int flat_trims = 0;               // FlatTrimChanged events seen
};

FlyingState to_flying_state(FlyingStateCode code);
// "none", "user", "cut_out", "critical_battery", "low_battery", "too_much_angle", ...
std::string_view alert_name(AlertCode code);
// True for the alerts after which a mission must land: any battery alert.
bool is_battery_alert(AlertCode code);

// Applies one event (an ARCommands payload) to `state`. Returns false for an event semvtr does
// not use (it is then ignored); throws DecodeError, leaving `state` unchanged, when the event is
// shorter than its definition or carries a number that is not finite (NaN, infinity).
bool apply_event(std::span<const std::uint8_t> payload, DroneState& state);

}  // namespace semvtr::bebop
