// The mission runner's orders, from the API: each checks that it can be carried out now (else
// a MissionError saying why) and changes the runner's state under its lock.

#include <iostream>
#include <thread>

#include "detail/mission_runner_parts.hpp"
#include "detail/wire_codec.hpp"
#include "semvtr/server/mission_runner.hpp"

namespace semvtr::server {

using detail::airborne;
using detail::is_active;
using nlohmann::json;

void MissionRunner::ensure_taking_orders_locked() const {
  if (shutting_down_) throw MissionError(MissionError::Kind::unavailable, "the server is shutting down");
}

// Nothing starts on a state the drone has not reported: it might already be flying.
void MissionRunner::ensure_state_known_locked() const {
  if (!telemetry_.link_ok() || telemetry_.flying_state == FlyingState::unknown)
    throw MissionError(MissionError::Kind::conflict,
                       "the drone's link is " + std::string(to_string(telemetry_.link)) + " and its state " +
                           std::string(to_string(telemetry_.flying_state)) + ": wait until the link is connected");
}

void MissionRunner::ensure_idle_locked() const {
  ensure_taking_orders_locked();
  ensure_no_mission_locked();
  ensure_state_known_locked();
  if (telemetry_.flying_state == FlyingState::emergency)
    throw MissionError(MissionError::Kind::conflict,
                       simulator_ ? "the drone is in emergency: reset the simulator (POST /api/sim/reset)"
                                  : "the drone is in emergency: it must be restarted on the ground");
}

void MissionRunner::ensure_no_mission_locked() const {
  if (starting_teach_)
    throw MissionError(MissionError::Kind::conflict,
                       "a teach is starting (its route is being created): wait or stop it");
  if (pending_) throw MissionError(MissionError::Kind::conflict, "a mission is starting: stop it first");
  if (is_active(mission_.state()))
    throw MissionError(MissionError::Kind::conflict,
                       "the mission is " + std::string(to_string(mission_.state())) + ": stop it first");
}

void MissionRunner::ensure_can_teach_locked(Pilot pilot) const {
  ensure_idle_locked();
  if (pilot == Pilot::autopilot && !simulator_)
    throw MissionError(MissionError::Kind::conflict, "the teach autopilot needs the simulator (--drone sim)");
}

// The route folder is created (mkdir, writes, fsyncs) outside the lock, so that a slow disk
// never stalls the control loop; starting_teach_ keeps other missions out meanwhile, and a stop
// meanwhile cancels the teach before it takes off.
RouteManifest MissionRunner::teach(const std::string& name, Pilot pilot) {
  {
    std::lock_guard lock(mutex_);
    ensure_can_teach_locked(pilot);
    starting_teach_.emplace();
  }
  auto [id, writer] = create_route(name);
  std::unique_lock lock(mutex_);
  const std::optional<std::string> cancelled = starting_teach_->cancelled;
  starting_teach_.reset();
  try {
    ensure_can_teach_locked(pilot);  // e.g. the server began shutting down meanwhile (503 then)
    if (cancelled) throw MissionError(MissionError::Kind::conflict, "teach cancelled before it started: " + *cancelled);
  } catch (...) {
    lock.unlock();
    discard_new_route(std::move(writer), id);
    throw;
  }
  return start_teach_locked(id, name, pilot, std::move(writer));
}

RouteManifest MissionRunner::stop_teach() {
  std::unique_lock lock(mutex_);
  if (starting_teach_) {  // teach() removes the route it is creating
    RouteManifest cancelled;
    cancelled.id = starting_teach_->route_id;
    stop_mission_locked("stopped by the operator before take-off");
    return cancelled;
  }
  if (pending_ && pending_->kind == Pending::Kind::teach)
    stop_mission_locked("stopped by the operator before take-off");
  else if (mission_.state() != MissionState::teaching)
    throw MissionError(MissionError::Kind::conflict, "not teaching");
  else
    finish_teach_locked("stopped by the operator");
  return wait_route_closed(lock);
}

bool MissionRunner::repeat(const std::string& route_id, const std::optional<std::string>& profile, const json& patch,
                           const RepeatApproval& approve, bool keep_experience) {
  if (!is_valid_route_id(route_id))
    throw MissionError(MissionError::Kind::invalid, "route: '" + route_id + "' is not a valid route id");
  Config config = config_.mission;
  try {
    if (profile) config = Config::named(*profile);
    if (!patch.is_null() && !patch.empty()) config = apply_config_patch(config, patch);
  } catch (const std::invalid_argument& e) {
    throw MissionError(MissionError::Kind::invalid, std::string("config: ") + e.what());
  }
  LoadedRoute loaded;
  try {
    loaded = store_.load(route_id);  // outside the lock: reads a file
  } catch (const StoreError& e) {
    throw MissionError(
        e.kind == StoreError::Kind::not_found ? MissionError::Kind::not_found : MissionError::Kind::conflict, e.what());
  }
  if (loaded.route.keyframes.empty())
    throw MissionError(MissionError::Kind::conflict, "route " + route_id + " has no keyframes");
  // Its experiences too (outside the lock: files): the matcher reads each keyframe's best scene.
  try {
    LoadedExperiences experiences = store_.load_experiences(route_id);
    for (const std::string& problem : experiences.problems) log("warn", problem);
    loaded.route.experiences = std::move(experiences.experiences);
  } catch (const StoreError& e) {
    log("warn", std::string("repeating with the teach alone: ") + e.what());
  }
  if (approve && !approve(loaded.route, config)) return false;
  std::lock_guard lock(mutex_);
  ensure_idle_locked();
  route_ = loaded.manifest;
  pilot_ = Pilot::none;
  keep_experience_ = keep_experience;
  auto route = std::make_shared<const Route>(std::move(loaded.route));
  pending_ = std::make_unique<Pending>(
      Pending{Pending::Kind::repeat, loaded.manifest.name, std::move(route), config, Clock::now()});
  if (!airborne(telemetry_)) vehicle_->takeoff();
  hold_commands_ = false;
  return true;
}

void MissionRunner::stop_mission(const std::string& reason) {
  std::lock_guard lock(mutex_);
  stop_mission_locked(reason);
}

void MissionRunner::takeoff() {
  std::lock_guard lock(mutex_);
  ensure_taking_orders_locked();
  ensure_state_known_locked();
  if (telemetry_.flying_state == FlyingState::emergency)
    throw MissionError(MissionError::Kind::conflict, "the drone is in emergency");
  hold_commands_ = false;
  vehicle_->takeoff();
  log("info", "take-off requested");
}

void MissionRunner::land() {
  std::lock_guard lock(mutex_);
  land_locked("landing");
  log("info", "landing requested");
}

void MissionRunner::land_locked(const std::string& reason) {
  stop_mission_safely_locked(reason);
  hold_commands_ = true;  // no hover commands fighting the landing
  vehicle_->land();
}

void MissionRunner::emergency() {
  vehicle_->emergency();  // first, without waiting for the lock
  std::lock_guard lock(mutex_);
  hold_commands_ = true;
  stop_mission_safely_locked("emergency");
  log("error", "EMERGENCY: motors cut");
}

void MissionRunner::stick(const VelocityCommand& command) {
  std::lock_guard lock(mutex_);
  ensure_taking_orders_locked();
  if (!manual_allowed_locked()) {
    if (!airborne(telemetry_))
      throw MissionError(MissionError::Kind::conflict, "the drone is not flying: take off first");
    throw MissionError(MissionError::Kind::conflict, "manual piloting is not possible while " +
                                                         std::string(to_string(mission_.state())) +
                                                         (pilot_ == Pilot::autopilot ? " with the autopilot" : ""));
  }
  stick_ = command;
  stick_time_ = Clock::now();
}

void MissionRunner::reset_simulator() {
  if (!simulator_) throw MissionError(MissionError::Kind::not_found, "there is no simulator");
  std::lock_guard lock(mutex_);
  ensure_taking_orders_locked();
  ensure_no_mission_locked();  // also the way out of a simulated crash
  simulator_->reset_to_start();
  hold_commands_ = false;
  log("info", "simulator reset: hovering at the start of the teach path");
}

RouteManifest MissionRunner::rename_route(const std::string& route_id, const std::string& name) {
  RouteManifest renamed = store_.rename(route_id, name);
  observer_->on_routes_changed("renamed", route_id);
  return renamed;
}

void MissionRunner::delete_route(const std::string& route_id) {
  if (route_in_use(route_id))
    throw MissionError(MissionError::Kind::conflict, "route " + route_id + " is in use by the mission: stop it first");
  store_.remove(route_id);
  observer_->on_routes_changed("deleted", route_id);
}

bool MissionRunner::route_in_use(const std::string& route_id) const {
  std::lock_guard lock(mutex_);
  if (starting_teach_ && starting_teach_->route_id == route_id) return true;
  return route_ && route_->id == route_id && (pending_ || is_active(mission_.state()));
}

void MissionRunner::shutdown_flight(std::chrono::milliseconds timeout) {
  {
    std::lock_guard lock(mutex_);
    shutting_down_ = true;  // first: no new orders while it lands
    stop_mission_safely_locked("the server is shutting down");
    if (telemetry_.flying_state != FlyingState::landed && telemetry_.flying_state != FlyingState::emergency) {
      vehicle_->command(VelocityCommand::hover());
      hold_commands_ = true;
      vehicle_->land();
      log("info", "shutting down: landing");
    }
  }
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    const auto s = vehicle_->telemetry().flying_state;
    if (s == FlyingState::landed || s == FlyingState::emergency) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::cerr << "semvtr serve: the drone did not report landed within the shutdown timeout\n";
}

}  // namespace semvtr::server
