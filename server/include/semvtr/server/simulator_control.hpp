#pragma once
// The SimulatorControl of a SimulatedDrone: its teach autopilot, and reset to the route start.

#include <memory>

#include "semvtr/drone/simulated_drone.hpp"
#include "semvtr/server/pipeline.hpp"

namespace semvtr::server {

// The start pose of the world's teach path: its first waypoint at the teach altitude, facing
// along the first segment.
Pose teach_start_pose(const World& world);

// reset_to_start() puts the drone hovering at teach_start_pose (a clean start for a repeat).
std::unique_ptr<SimulatorControl> make_simulator_control(std::shared_ptr<SimulatedDrone> drone);

}  // namespace semvtr::server
