#pragma once
// The ARSDK3 messages semvtr uses, written by hand from Parrot's XML (shared/arsdk-xml; a test
// cross-checks every entry), with builders for the commands and events.

#include <cstdint>
#include <span>
#include <string_view>

#include "semvtr/core/types.hpp"
#include "semvtr/drone/bebop/command.hpp"

namespace semvtr::bebop {

// One message definition: where it lives in the XML, its id, its argument types in order
// (XML type names, space separated), and the buffer it travels on (fact sheet §6).
struct MessageSpec {
  std::string_view project, klass, name;
  CommandId id;
  std::string_view args;
  std::uint8_t buffer;
  bool legacy_only = false;  // removed from the master XML, present in legacy-branch
};
std::span<const MessageSpec> message_table();

namespace ids {
// controller -> drone
inline constexpr CommandId flat_trim{1, 0, 0};
inline constexpr CommandId take_off{1, 0, 1};
inline constexpr CommandId pcmd{1, 0, 2};
inline constexpr CommandId landing{1, 0, 3};
inline constexpr CommandId emergency{1, 0, 4};
inline constexpr CommandId camera_orientation{1, 1, 0};
inline constexpr CommandId camera_orientation_v2{1, 1, 1};
inline constexpr CommandId max_tilt{1, 2, 1};
inline constexpr CommandId max_vertical_speed{1, 11, 0};
inline constexpr CommandId max_rotation_speed{1, 11, 1};
inline constexpr CommandId video_enable{1, 21, 0};
inline constexpr CommandId video_stream_mode{1, 21, 1};
inline constexpr CommandId all_settings{0, 2, 0};
inline constexpr CommandId all_states{0, 4, 0};
inline constexpr CommandId current_date{0, 4, 1};
inline constexpr CommandId current_time{0, 4, 2};
// drone -> controller
inline constexpr CommandId disconnection{0, 1, 0};
inline constexpr CommandId all_settings_changed{0, 3, 0};
inline constexpr CommandId product_version_changed{0, 3, 3};
inline constexpr CommandId all_states_changed{0, 5, 0};
inline constexpr CommandId battery_state_changed{0, 5, 1};
inline constexpr CommandId wifi_signal_changed{0, 5, 7};
inline constexpr CommandId camera_settings_changed{0, 15, 0};
inline constexpr CommandId flat_trim_changed{1, 4, 0};
inline constexpr CommandId flying_state_changed{1, 4, 1};
inline constexpr CommandId alert_state_changed{1, 4, 2};
inline constexpr CommandId position_changed{1, 4, 4};
inline constexpr CommandId speed_changed{1, 4, 5};
inline constexpr CommandId attitude_changed{1, 4, 6};
inline constexpr CommandId altitude_changed{1, 4, 8};
inline constexpr CommandId max_tilt_changed{1, 6, 1};
inline constexpr CommandId max_vertical_speed_changed{1, 12, 0};
inline constexpr CommandId max_rotation_speed_changed{1, 12, 1};
inline constexpr CommandId video_enable_changed{1, 22, 0};
inline constexpr CommandId video_stream_mode_changed{1, 22, 1};
inline constexpr CommandId default_camera_orientation{1, 25, 1};
inline constexpr CommandId camera_orientation_v2_changed{1, 25, 2};
inline constexpr CommandId default_camera_orientation_v2{1, 25, 3};
}  // namespace ids

// ardrone3.PilotingState.FlyingStateChanged.state, in XML order.
enum class FlyingStateCode : std::int32_t {
  landed,
  takingoff,
  hovering,
  flying,
  landing,
  emergency,
  usertakeoff,
  motor_ramping,
  emergency_landing
};
// ardrone3.PilotingState.AlertStateChanged.state, in XML order.
enum class AlertCode : std::int32_t {
  none,
  user,
  cut_out,
  critical_battery,
  low_battery,
  too_much_angle,
  almost_empty_battery,
  magneto_pertubation,
  magneto_low_earth_field
};
// ardrone3.MediaStreamingState.VideoEnableChanged.enabled
enum class VideoStateCode : std::int32_t { enabled, disabled, error };

// The PCMD arguments. roll/pitch/yaw/gaz are percent -100..100 of MaxTilt / MaxTilt /
// MaxRotationSpeed / MaxVerticalSpeed; +roll banks right, +pitch flies forward, +yaw turns
// clockwise, +gaz climbs; flag 1 applies roll and pitch.
struct Pcmd {
  std::uint8_t flag = 0;
  std::int8_t roll = 0, pitch = 0, yaw = 0, gaz = 0;
  std::uint32_t timestamp_and_seq = 0;  // high 8 bits command seq, low 24 bits ms; 0 works
  bool operator==(const Pcmd&) const = default;
};
// to_pcmd / to_velocity, what the percentages mean to the airframe: airframe.hpp.

// Command payloads (ARCommands bytes, without the ARNetworkAL header).
namespace msg {
Bytes flat_trim();
Bytes take_off();
Bytes landing();
Bytes emergency();
Bytes pcmd(const Pcmd& p);
Bytes camera_orientation_v2(float tilt_deg, float pan_deg);
Bytes camera_orientation(std::int8_t tilt_deg, std::int8_t pan_deg);
Bytes max_tilt(float degrees);
Bytes max_vertical_speed(float mps);
Bytes max_rotation_speed(float dps);
Bytes video_enable(bool on);
Bytes video_stream_mode(std::int32_t mode);  // 0 low latency
Bytes all_settings();
Bytes all_states();
Bytes current_date(std::string_view yyyy_mm_dd);    // "2024-05-01"
Bytes current_time(std::string_view thhmmss_zone);  // "T143005+0200"

// Event payloads, as the drone sends them.
Bytes all_settings_changed();
Bytes all_states_changed();
Bytes battery_state_changed(std::uint8_t percent);
Bytes flying_state_changed(FlyingStateCode state);
Bytes alert_state_changed(AlertCode state);
Bytes speed_changed(float north_mps, float east_mps, float down_mps);
Bytes attitude_changed(float roll_rad, float pitch_rad, float yaw_rad);
Bytes altitude_changed(double metres);
Bytes position_changed(double latitude, double longitude, double altitude);
Bytes setting_changed(CommandId id, float current, float min, float max);
Bytes video_enable_changed(VideoStateCode state);
Bytes video_stream_mode_changed(std::int32_t mode);
Bytes product_version_changed(std::string_view software, std::string_view hardware);
Bytes default_camera_orientation(std::int8_t tilt_deg, std::int8_t pan_deg);
Bytes default_camera_orientation_v2(float tilt_deg, float pan_deg);
Bytes camera_settings_changed(float fov, float pan_max, float pan_min, float tilt_max, float tilt_min);
}  // namespace msg

}  // namespace semvtr::bebop
