// The mission runner's step: a frame in, the pending mission started, the Mission fed, the
// command sent, the step told to the observer; and what it reports (mission_runner.hpp).

#include "semvtr/server/mission_runner.hpp"

#include <cmath>
#include <iostream>

#include "detail/mission_runner_parts.hpp"

namespace semvtr::server {

using detail::airborne;
using detail::battery_low;
using detail::is_active;
using nlohmann::json;

std::string_view to_string(Pilot pilot) {
  switch (pilot) {
    case Pilot::none:
      return "none";
    case Pilot::manual:
      return "manual";
    case Pilot::autopilot:
      return "autopilot";
  }
  return "none";
}

std::string_view to_string(CommandSource source) {
  switch (source) {
    case CommandSource::mission:
      return "mission";
    case CommandSource::manual:
      return "manual";
    case CommandSource::autopilot:
      return "autopilot";
    case CommandSource::hover:
      return "hover";
  }
  return "hover";
}

// The same control loop fault is told to the operator again at most this often.
constexpr auto kFaultReportInterval = std::chrono::seconds(5);

MissionRunner::MissionRunner(std::shared_ptr<Vehicle> vehicle, RouteStore& store, PipelineConfig config,
                             std::unique_ptr<MissionObserver> observer)
    : vehicle_(std::move(vehicle)),
      store_(store),
      config_(std::move(config)),
      simulator_(vehicle_->simulator()),
      observer_(std::move(observer)),
      camera_(vehicle_->camera()),
      description_(vehicle_->describe()),
      mission_(config_.mission),
      telemetry_(vehicle_->telemetry()),
      flights_(store.data_dir(), config_.flights) {}

MissionRunner::~MissionRunner() { finish_writes(); }

void MissionRunner::step(const Frame& frame, const std::vector<Detection>* detections) {
  std::lock_guard lock(mutex_);
  telemetry_ = frame.telemetry;
  if (frame.T_world_body) pose_ = frame.T_world_body;
  start_pending_locked(telemetry_);
  poll_recorder_locked();
  if (!telemetry_.link_ok() && (is_active(mission_.state()) || pending_))
    stop_mission_locked("lost the link to the drone");
  if (battery_low(telemetry_) && airborne(telemetry_) && (is_active(mission_.state()) || pending_))
    land_on_low_battery_locked();
  std::optional<Mission::Step> step;
  if (is_active(mission_.state()) && detections) observe_locked(frame, *detections, step);
  choose_command_locked(step);
  report_step_locked(frame, detections, step);
  end_flight_locked();
  end_experience_locked();
}

void MissionRunner::observe_locked(const Frame& frame, const std::vector<Detection>& detections,
                                   std::optional<Mission::Step>& step) {
  if (mission_.state() == MissionState::teaching && frame.T_world_body && last_pose_)
    teach_length_m_ += std::hypot(frame.T_world_body->x - last_pose_->x, frame.T_world_body->y - last_pose_->y,
                                  frame.T_world_body->z - last_pose_->z);
  if (frame.T_world_body) last_pose_ = frame.T_world_body;
  const VehicleState vehicle = own_state(frame.telemetry, frame.T_world_body);
  step = mission_.observe(frame.timestamp_s, detections, vehicle);
  record_tick_locked(frame, detections, vehicle, *step);
  record_experience_locked(frame, vehicle, *step);
  if (step->keyframe && recorder_) record_keyframe_locked(*step->keyframe, frame.image);
  last_step_ = step;
  if (step->repeat && step->repeat->match) last_match_ = step->repeat->match;
}

// The mission's command while repeating, the stick's within the deadman, else hover.
void MissionRunner::choose_command_locked(const std::optional<Mission::Step>& step) {
  const MissionState state = mission_.state();
  if (state == MissionState::relocalizing || state == MissionState::repeating) {
    send_command_locked(step ? step->command : last_command_, CommandSource::mission);
  } else if (state == MissionState::teaching && pilot_ == Pilot::autopilot) {
    last_source_ = CommandSource::autopilot;
    if (simulator_ && !simulator_->autopilot_active())
      finish_teach_locked("the autopilot reached the end of the teach path");
  } else if (airborne(telemetry_) && !hold_commands_) {
    const bool fresh = manual_allowed_locked() && Clock::now() - stick_time_ < config_.deadman;
    send_command_locked(fresh ? stick_ : VelocityCommand::hover(),
                        fresh ? CommandSource::manual : CommandSource::hover);
  }
}

// Tells the observer; a mission that ended is also told to the operator's log, once.
void MissionRunner::report_step_locked(const Frame& frame, const std::vector<Detection>* detections,
                                       const std::optional<Mission::Step>& step) {
  const MissionState state = mission_.state();
  const bool changed = state != reported_state_ || mission_.reason() != reported_reason_;
  if (changed) {
    if (state == MissionState::finished || state == MissionState::aborted)
      log(state == MissionState::finished ? "info" : "warn",
          "mission " + std::string(to_string(state)) + (mission_.reason().empty() ? "" : ": " + mission_.reason()));
    reported_state_ = state;
    reported_reason_ = mission_.reason();
  }
  const bool repeat = last_source_ == CommandSource::mission && last_step_ && last_step_->repeat;
  const std::function<MissionSnapshot()> snapshot = [this] { return snapshot_locked(); };
  observer_->on_step({frame, detections, step, changed, last_source_, last_command_,
                      repeat ? &last_step_->repeat->control : nullptr, mission_, route_, snapshot});
}

// A mission does not fly on a low battery: it ends, and the drone lands where it is.
void MissionRunner::land_on_low_battery_locked() {
  land_locked("the battery is low: landing");
  log("warn", "the battery is low: the mission stopped and the drone is landing");
}

void MissionRunner::on_fault(const std::string& what) noexcept {
  try {
    std::lock_guard lock(mutex_);
    const std::string reason = "control loop fault: " + what;
    report_fault_locked(reason);
    if (mission_.state() == MissionState::teaching)
      abort_teach_locked(reason);
    else
      stop_mission_locked(reason);  // hovers when airborne
    return;
  } catch (const std::exception& e) {
    std::cerr << "semvtr serve: error: handling a control loop fault (" << what << ") failed: " << e.what() << "\n";
  }
  try {
    vehicle_->command(VelocityCommand::hover());
  } catch (const std::exception& e) {
    std::cerr << "semvtr serve: error: cannot command hover after a control loop fault: " << e.what() << "\n";
  }
}

// A fault that repeats at once (a vehicle that keeps throwing) is told once every few seconds.
void MissionRunner::report_fault_locked(const std::string& reason) {
  const auto now = Clock::now();
  if (reason == fault_report_.what && now - fault_report_.at <= kFaultReportInterval) {
    ++fault_report_.repeats;
    return;
  }
  const int repeats = std::exchange(fault_report_.repeats, 0);
  log_fault(reason + (repeats > 0 ? " (" + std::to_string(repeats) + " more faults since the last report)" : ""));
  fault_report_.what = reason;
  fault_report_.at = now;
}

void MissionRunner::log(const std::string& level, const std::string& message) { observer_->on_log(level, message); }

void MissionRunner::log_fault(const std::string& message) noexcept {
  try {
    log("error", message);
  } catch (const std::exception& e) {
    std::cerr << "semvtr serve: error: " << message << " (the operator's log failed: " << e.what() << ")\n";
  }
}

void MissionRunner::start_pending_locked(const Telemetry& telemetry) {
  if (!pending_) return;
  if (!airborne(telemetry)) {
    if (Clock::now() - pending_->since > config_.takeoff_timeout) {
      const bool teach = pending_->kind == Pending::Kind::teach;
      if (teach) close_route_locked({{"cancelled", "the drone did not take off"}}, "cancelled", {});
      pending_.reset();
      log("error", std::string(teach ? "teach" : "repeat") + " cancelled: the drone did not take off");
    }
    return;
  }
  hold_commands_ = false;
  mission_start_ = Clock::now();
  finished_experience_.reset();
  last_step_.reset();
  last_match_.reset();
  if (pending_->kind == Pending::Kind::teach) {
    mission_.start_teach(pending_->name, camera_);
    start_flight_locked(FlightKind::teach, mission_.config(), *pending_);
    teach_length_m_ = 0;
    last_pose_.reset();
    log("info", "teaching '" + pending_->name + "' (" + std::string(to_string(pilot_)) + " pilot)");
  } else {
    mission_.start_repeat(pending_->route, pending_->config);
    start_flight_locked(FlightKind::repeat, pending_->config, *pending_);
    experience_.reset();
    experience_ids_.clear();
    for (const Experience& e : pending_->route->experiences) experience_ids_.push_back(e.id);
    // Always recorded: the operator may keep a finished repeat after it (keep_last_repeat).
    experience_.emplace(pending_->route->size(), pending_->route->experiences.size());
    log("info", "repeating '" + pending_->name + "' (" + std::to_string(pending_->route->size()) + " keyframes)");
  }
  pending_.reset();
}

void MissionRunner::send_command_locked(const VelocityCommand& command, CommandSource source) {
  vehicle_->command(command);
  last_command_ = command;
  last_source_ = source;
}

void MissionRunner::stop_mission_locked(const std::string& reason) {
  if (starting_teach_ && !starting_teach_->cancelled) {
    starting_teach_->cancelled = reason;
    log("info", "teach cancelled while its route was being created: " + reason);
  }
  if (pending_) {
    if (pending_->kind == Pending::Kind::teach) close_route_locked({{"cancelled", reason}}, "cancelled: " + reason, {});
    pending_.reset();
    pilot_ = Pilot::none;
    log("info", "mission cancelled before take-off: " + reason);
  }
  if (mission_.state() == MissionState::teaching) {
    finish_teach_locked(reason);
  } else if (is_active(mission_.state())) {
    mission_.stop(reason);
    log("warn", "mission stopped: " + reason);
  }
  stick_time_ = {};
  end_flight_locked();
  if (airborne(telemetry_)) send_command_locked(VelocityCommand::hover(), CommandSource::hover);
}

// For land, emergency and shutdown: whatever fails here, their own action still goes out.
void MissionRunner::stop_mission_safely_locked(const std::string& reason) noexcept {
  try {
    stop_mission_locked(reason);
  } catch (const std::exception& e) {
    log_fault("stopping the mission (" + reason + ") failed: " + e.what());
  }
}

bool MissionRunner::manual_allowed_locked() const {
  const MissionState s = mission_.state();
  return !pending_ && airborne(telemetry_) &&
         (!is_active(s) || (s == MissionState::teaching && pilot_ == Pilot::manual));
}

// ---- what it reports -----------------------------------------------------------------------

MissionSnapshot MissionRunner::snapshot() const {
  std::lock_guard lock(mutex_);
  return snapshot_locked();
}

MissionSnapshot MissionRunner::snapshot_locked() const {
  MissionSnapshot s;
  s.state = mission_.state();
  const bool repeating = s.state == MissionState::relocalizing || s.state == MissionState::repeating;
  if (s.state == MissionState::finished || s.state == MissionState::aborted) s.reason = mission_.reason();
  if (s.state == MissionState::teaching || pending_) s.pilot = pilot_;
  if (pending_)
    s.starting = pending_->kind == Pending::Kind::teach ? "teach" : "repeat";
  else if (starting_teach_)
    s.starting = "teach";
  s.route = route_;
  s.experience_to_keep = finished_experience_.has_value() && s.state == MissionState::finished;
  if (recorder_) s.keyframes_queued = recorder_->queued();
  if (is_active(s.state) && mission_start_)
    s.elapsed_s = std::chrono::duration<double>(Clock::now() - *mission_start_).count();
  if (repeating || s.state == MissionState::finished) {
    if (last_step_ && last_step_->repeat) {
      const RepeatStep& r = *last_step_->repeat;
      if (r.keyframe) s.keyframe = r.keyframe->value;
      s.localized = r.localized;
    }
    if (last_match_) s.score = last_match_->score;
    if (const Repeater* repeater = mission_.repeater()) s.progress = repeater->progress();
  }
  s.telemetry = telemetry_;
  s.pose = pose_;
  s.description = description_;
  s.simulator = simulator_ != nullptr;
  s.camera = camera_;
  return s;
}

}  // namespace semvtr::server
