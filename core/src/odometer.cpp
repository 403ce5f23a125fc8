#include "semvtr/core/odometer.hpp"

#include <algorithm>
#include <cmath>

namespace semvtr {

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
