#pragma once
// What only a simulator can do, reached through Vehicle::simulator() (none on a real drone): its
// world, a simulated pilot that flies the world's teach path by itself, and putting the drone
// back at the start. Thread-safe like the vehicle that offers it.

#include "semvtr/drone/world.hpp"

namespace semvtr {

class SimulatorControl {
 public:
  virtual ~SimulatorControl() = default;
  virtual const World& world() const = 0;
  // Puts the drone hovering at teach_start_pose and flies the teach path to its end, then hovers.
  virtual void start_autopilot() = 0;
  virtual bool autopilot_active() const = 0;  // false once the end of the path is reached
  virtual void stop_autopilot() = 0;          // hover where it is
  // Hovering at teach_start_pose (a clean start for a repeat); ends the autopilot.
  virtual void reset_to_start() = 0;
};

}  // namespace semvtr
