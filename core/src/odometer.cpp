#include "semvtr/core/odometer.hpp"

#include <algorithm>
#include <cmath>

namespace semvtr {

std::vector<double> taught_translation(const Route& route, double turn_m_per_rad) {
  const auto& kf = route.keyframes;
  if (std::any_of(kf.begin(), kf.end(), [](const Keyframe& k) { return !k.odometer_m.has_value(); })) return {};
  std::vector<double> out(kf.size(), 0.0);
  for (std::size_t i = 1; i < kf.size(); ++i) {
    double step = *kf[i].odometer_m - *kf[i - 1].odometer_m;
    if (kf[i].heading_rad && kf[i - 1].heading_rad)
      step -= turn_m_per_rad * std::abs(heading_turn(*kf[i].heading_rad, *kf[i - 1].heading_rad));
    out[i] = out[i - 1] + std::max(0.0, step);
  }
  return out;
}

void Odometer::advance(double t_s, const VehicleState& vehicle) {
  if (vehicle.v_world) {
    if (!path_m_)
      path_m_ = 0.0;
    else if (last_t_s_) {
      const double dt = std::clamp(t_s - *last_t_s_, 0.0, max_step_s);
      *path_m_ += std::hypot(vehicle.v_world->x, vehicle.v_world->y) * dt;
    }
  }
  if (path_m_ && vehicle.heading_rad && last_heading_rad_)
    *path_m_ += turn_m_per_rad_ * std::abs(heading_turn(*vehicle.heading_rad, *last_heading_rad_));
  last_t_s_ = t_s;
  if (vehicle.heading_rad) last_heading_rad_ = vehicle.heading_rad;
}

}  // namespace semvtr
