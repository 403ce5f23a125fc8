#include "semvtr/drone/bebop/events.hpp"

#include <cmath>
#include <numbers>

namespace semvtr::bebop {
namespace {

double wrap_pi(double a) { return std::remainder(a, 2 * std::numbers::pi); }

// A NaN or an infinity from the wire would reach the controller and the route file.
template <class T> T finite(CommandReader& r, T value) {
  if (!std::isfinite(value)) throw DecodeError("event " + to_string(r.id()) + " carries a number that is not finite");
  return value;
}
float f32(CommandReader& r) { return finite(r, r.f32()); }
double f64(CommandReader& r) { return finite(r, r.f64()); }

SettingRange read_range(CommandReader& r) {
  SettingRange s;
  s.current = f32(r);
  s.min = f32(r);
  s.max = f32(r);
  return s;
}

}  // namespace

FlyingState to_flying_state(FlyingStateCode code) {
  switch (code) {
    case FlyingStateCode::landed:
      return FlyingState::landed;
    case FlyingStateCode::takingoff:
    case FlyingStateCode::usertakeoff:
    case FlyingStateCode::motor_ramping:
      return FlyingState::takingoff;
    case FlyingStateCode::hovering:
      return FlyingState::hovering;
    case FlyingStateCode::flying:
      return FlyingState::flying;
    case FlyingStateCode::landing:
    case FlyingStateCode::emergency_landing:
      return FlyingState::landing;
    case FlyingStateCode::emergency:
      return FlyingState::emergency;
  }
  return FlyingState::emergency;  // an unknown state is treated as the worst
}

std::string_view alert_name(AlertCode code) {
  switch (code) {
    case AlertCode::none:
      return "none";
    case AlertCode::user:
      return "user";
    case AlertCode::cut_out:
      return "cut_out";
    case AlertCode::critical_battery:
      return "critical_battery";
    case AlertCode::low_battery:
      return "low_battery";
    case AlertCode::too_much_angle:
      return "too_much_angle";
    case AlertCode::almost_empty_battery:
      return "almost_empty_battery";
    case AlertCode::magneto_pertubation:
      return "magneto_perturbation";
    case AlertCode::magneto_low_earth_field:
      return "magneto_low_earth_field";
  }
  return "unknown";
}

bool is_battery_alert(AlertCode code) {
  return code == AlertCode::low_battery || code == AlertCode::critical_battery ||
         code == AlertCode::almost_empty_battery;
}

bool apply_event(std::span<const std::uint8_t> payload, DroneState& s) {
  auto reader = CommandReader::open(payload);
  if (!reader) throw DecodeError("event shorter than its 4-byte header");
  CommandReader& r = *reader;
  Telemetry& t = s.telemetry;
  const CommandId id = r.id();
  if (id == ids::battery_state_changed) {
    t.battery_percent = r.u8();
  } else if (id == ids::flying_state_changed) {
    const auto code = static_cast<FlyingStateCode>(r.enumeration());
    s.flying_code = code;
    t.flying_state = to_flying_state(code);
  } else if (id == ids::alert_state_changed) {
    s.alert = static_cast<AlertCode>(r.enumeration());
  } else if (id == ids::attitude_changed) {
    // Every argument is read before any is stored: a bad event changes nothing.
    const double roll = f32(r), pitch = f32(r), yaw = f32(r);
    t.roll_rad = roll;
    t.pitch_rad = pitch;
    t.yaw_rad = wrap_pi(std::numbers::pi / 2 - yaw);
  } else if (id == ids::speed_changed) {
    const double north = f32(r), east = f32(r), down = f32(r);
    t.speed_x_mps = east;
    t.speed_y_mps = north;
    t.speed_z_mps = -down;
  } else if (id == ids::altitude_changed) {
    t.altitude_m = f64(r);
  } else if (id == ids::max_tilt_changed) {
    s.max_tilt_deg = read_range(r);
  } else if (id == ids::max_vertical_speed_changed) {
    s.max_vertical_speed_mps = read_range(r);
  } else if (id == ids::max_rotation_speed_changed) {
    s.max_rotation_speed_dps = read_range(r);
  } else if (id == ids::video_enable_changed) {
    s.video = static_cast<VideoStateCode>(r.enumeration());
  } else if (id == ids::camera_settings_changed) {
    s.camera_hfov_deg = f32(r);
  } else if (id == ids::product_version_changed) {
    std::string software = r.string();
    s.hardware_version = r.string();
    s.software_version = std::move(software);
  } else if (id == ids::default_camera_orientation_v2) {
    f32(r);  // tilt and pan read first: a short event changes nothing
    f32(r);
    s.camera_orientation_v2 = true;
  } else if (id == ids::default_camera_orientation) {
    r.i8();
    r.i8();
  } else if (id == ids::all_settings_changed) {
    s.all_settings_received = true;
  } else if (id == ids::all_states_changed) {
    s.all_states_received = true;
  } else if (id == ids::disconnection) {
    s.drone_disconnected = true;
  } else if (id == ids::flat_trim_changed) {
    ++s.flat_trims;
  } else {
    return false;
  }
  return true;
}

}  // namespace semvtr::bebop
