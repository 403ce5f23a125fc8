#include "semvtr/server/simulator_control.hpp"

#include <cmath>

namespace semvtr::server {

Pose teach_start_pose(const World& world) {
  const auto& path = world.teach.path;
  Pose start;
  if (path.empty()) return start;
  start.x = path[0].x;
  start.y = path[0].y;
  start.z = world.teach.altitude_m;
  if (path.size() > 1) start.yaw = std::atan2(path[1].y - path[0].y, path[1].x - path[0].x);
  return start;
}

namespace {

class SimulatedDroneControl final : public SimulatorControl {
 public:
  explicit SimulatedDroneControl(std::shared_ptr<SimulatedDrone> drone) : drone_(std::move(drone)) {}
  void start_teach_autopilot() override { drone_->start_autopilot(); }
  bool teach_autopilot_active() const override { return drone_->autopilot_active(); }
  void stop_teach_autopilot() override { drone_->stop_autopilot(); }
  void reset_to_start() override { drone_->reset(teach_start_pose(drone_->world()), FlyingState::hovering); }

 private:
  std::shared_ptr<SimulatedDrone> drone_;
};

}  // namespace

std::unique_ptr<SimulatorControl> make_simulator_control(std::shared_ptr<SimulatedDrone> drone) {
  return std::make_unique<SimulatedDroneControl>(std::move(drone));
}

}  // namespace semvtr::server
