#include "semvtr/drone/bebop/messages.hpp"

#include <algorithm>
#include <cmath>

namespace semvtr::bebop {
namespace {

using namespace buffer_id;

constexpr MessageSpec kTable[] = {
    // controller -> drone
    {"ardrone3", "Piloting", "FlatTrim", ids::flat_trim, "", c2d_ack, true},
    {"ardrone3", "Piloting", "TakeOff", ids::take_off, "", c2d_ack},
    {"ardrone3", "Piloting", "PCMD", ids::pcmd, "u8 i8 i8 i8 i8 u32", c2d_non_ack},
    {"ardrone3", "Piloting", "Landing", ids::landing, "", c2d_ack},
    {"ardrone3", "Piloting", "Emergency", ids::emergency, "", c2d_emergency},
    {"ardrone3", "Camera", "Orientation", ids::camera_orientation, "i8 i8", c2d_non_ack},
    {"ardrone3", "Camera", "OrientationV2", ids::camera_orientation_v2, "float float", c2d_non_ack},
    {"ardrone3", "PilotingSettings", "MaxTilt", ids::max_tilt, "float", c2d_ack},
    {"ardrone3", "SpeedSettings", "MaxVerticalSpeed", ids::max_vertical_speed, "float", c2d_ack},
    {"ardrone3", "SpeedSettings", "MaxRotationSpeed", ids::max_rotation_speed, "float", c2d_ack},
    {"ardrone3", "MediaStreaming", "VideoEnable", ids::video_enable, "u8", c2d_ack},
    {"ardrone3", "MediaStreaming", "VideoStreamMode", ids::video_stream_mode, "enum", c2d_ack},
    {"common", "Settings", "AllSettings", ids::all_settings, "", c2d_ack},
    {"common", "Common", "AllStates", ids::all_states, "", c2d_ack},
    {"common", "Common", "CurrentDate", ids::current_date, "string", c2d_ack},
    {"common", "Common", "CurrentTime", ids::current_time, "string", c2d_ack},
    // drone -> controller
    {"common", "NetworkEvent", "Disconnection", ids::disconnection, "enum", d2c_event},
    {"common", "SettingsState", "AllSettingsChanged", ids::all_settings_changed, "", d2c_event},
    {"common", "SettingsState", "ProductVersionChanged", ids::product_version_changed, "string string", d2c_event},
    {"common", "CommonState", "AllStatesChanged", ids::all_states_changed, "", d2c_event},
    {"common", "CommonState", "BatteryStateChanged", ids::battery_state_changed, "u8", d2c_navdata},
    {"common", "CommonState", "WifiSignalChanged", ids::wifi_signal_changed, "i16", d2c_navdata},
    {"common", "CameraSettingsState", "CameraSettingsChanged", ids::camera_settings_changed,
     "float float float float float", d2c_event},
    {"ardrone3", "PilotingState", "FlatTrimChanged", ids::flat_trim_changed, "", d2c_event, true},
    {"ardrone3", "PilotingState", "FlyingStateChanged", ids::flying_state_changed, "enum", d2c_event},
    {"ardrone3", "PilotingState", "AlertStateChanged", ids::alert_state_changed, "enum", d2c_event},
    {"ardrone3", "PilotingState", "PositionChanged", ids::position_changed, "double double double", d2c_navdata},
    {"ardrone3", "PilotingState", "SpeedChanged", ids::speed_changed, "float float float", d2c_navdata},
    {"ardrone3", "PilotingState", "AttitudeChanged", ids::attitude_changed, "float float float", d2c_navdata},
    {"ardrone3", "PilotingState", "AltitudeChanged", ids::altitude_changed, "double", d2c_navdata},
    {"ardrone3", "PilotingSettingsState", "MaxTiltChanged", ids::max_tilt_changed, "float float float", d2c_event},
    {"ardrone3", "SpeedSettingsState", "MaxVerticalSpeedChanged", ids::max_vertical_speed_changed, "float float float",
     d2c_event},
    {"ardrone3", "SpeedSettingsState", "MaxRotationSpeedChanged", ids::max_rotation_speed_changed, "float float float",
     d2c_event},
    {"ardrone3", "MediaStreamingState", "VideoEnableChanged", ids::video_enable_changed, "enum", d2c_event},
    {"ardrone3", "MediaStreamingState", "VideoStreamModeChanged", ids::video_stream_mode_changed, "enum", d2c_event},
    {"ardrone3", "CameraState", "defaultCameraOrientation", ids::default_camera_orientation, "i8 i8", d2c_event},
    {"ardrone3", "CameraState", "OrientationV2", ids::camera_orientation_v2_changed, "float float", d2c_navdata},
    {"ardrone3", "CameraState", "defaultCameraOrientationV2", ids::default_camera_orientation_v2, "float float",
     d2c_event},
};

Bytes bare(CommandId id) { return CommandWriter(id).take(); }

}  // namespace

std::span<const MessageSpec> message_table() { return kTable; }

namespace msg {

Bytes flat_trim() { return bare(ids::flat_trim); }
Bytes take_off() { return bare(ids::take_off); }
Bytes landing() { return bare(ids::landing); }
Bytes emergency() { return bare(ids::emergency); }
Bytes pcmd(const Pcmd& p) {
  return CommandWriter(ids::pcmd).u8(p.flag).i8(p.roll).i8(p.pitch).i8(p.yaw).i8(p.gaz).u32(p.timestamp_and_seq).take();
}
Bytes camera_orientation_v2(float tilt_deg, float pan_deg) {
  return CommandWriter(ids::camera_orientation_v2).f32(tilt_deg).f32(pan_deg).take();
}
Bytes camera_orientation(std::int8_t tilt_deg, std::int8_t pan_deg) {
  return CommandWriter(ids::camera_orientation).i8(tilt_deg).i8(pan_deg).take();
}
Bytes max_tilt(float degrees) { return CommandWriter(ids::max_tilt).f32(degrees).take(); }
Bytes max_vertical_speed(float mps) { return CommandWriter(ids::max_vertical_speed).f32(mps).take(); }
Bytes max_rotation_speed(float dps) { return CommandWriter(ids::max_rotation_speed).f32(dps).take(); }
Bytes video_enable(bool on) { return CommandWriter(ids::video_enable).u8(on ? 1 : 0).take(); }
Bytes video_stream_mode(std::int32_t mode) { return CommandWriter(ids::video_stream_mode).enumeration(mode).take(); }
Bytes all_settings() { return bare(ids::all_settings); }
Bytes all_states() { return bare(ids::all_states); }
Bytes current_date(std::string_view d) { return CommandWriter(ids::current_date).string(d).take(); }
Bytes current_time(std::string_view t) { return CommandWriter(ids::current_time).string(t).take(); }

Bytes all_settings_changed() { return bare(ids::all_settings_changed); }
Bytes all_states_changed() { return bare(ids::all_states_changed); }
Bytes battery_state_changed(std::uint8_t percent) {
  return CommandWriter(ids::battery_state_changed).u8(percent).take();
}
Bytes flying_state_changed(FlyingStateCode s) {
  return CommandWriter(ids::flying_state_changed).enumeration(static_cast<std::int32_t>(s)).take();
}
Bytes alert_state_changed(AlertCode s) {
  return CommandWriter(ids::alert_state_changed).enumeration(static_cast<std::int32_t>(s)).take();
}
Bytes speed_changed(float north, float east, float down) {
  return CommandWriter(ids::speed_changed).f32(north).f32(east).f32(down).take();
}
Bytes attitude_changed(float roll, float pitch, float yaw) {
  return CommandWriter(ids::attitude_changed).f32(roll).f32(pitch).f32(yaw).take();
}
Bytes altitude_changed(double metres) { return CommandWriter(ids::altitude_changed).f64(metres).take(); }
Bytes position_changed(double latitude, double longitude, double altitude) {
  return CommandWriter(ids::position_changed).f64(latitude).f64(longitude).f64(altitude).take();
}
Bytes setting_changed(CommandId id, float current, float min, float max) {
  return CommandWriter(id).f32(current).f32(min).f32(max).take();
}
Bytes video_enable_changed(VideoStateCode s) {
  return CommandWriter(ids::video_enable_changed).enumeration(static_cast<std::int32_t>(s)).take();
}
Bytes video_stream_mode_changed(std::int32_t mode) {
  return CommandWriter(ids::video_stream_mode_changed).enumeration(mode).take();
}
Bytes product_version_changed(std::string_view software, std::string_view hardware) {
  return CommandWriter(ids::product_version_changed).string(software).string(hardware).take();
}
Bytes default_camera_orientation(std::int8_t tilt_deg, std::int8_t pan_deg) {
  return CommandWriter(ids::default_camera_orientation).i8(tilt_deg).i8(pan_deg).take();
}
Bytes default_camera_orientation_v2(float tilt_deg, float pan_deg) {
  return CommandWriter(ids::default_camera_orientation_v2).f32(tilt_deg).f32(pan_deg).take();
}
Bytes camera_settings_changed(float fov, float pan_max, float pan_min, float tilt_max, float tilt_min) {
  return CommandWriter(ids::camera_settings_changed)
      .f32(fov)
      .f32(pan_max)
      .f32(pan_min)
      .f32(tilt_max)
      .f32(tilt_min)
      .take();
}

}  // namespace msg
}  // namespace semvtr::bebop
