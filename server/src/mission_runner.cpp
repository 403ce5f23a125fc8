#include "semvtr/server/mission_runner.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <thread>

#include "detail/route_recorder.hpp"
#include "detail/wire_codec.hpp"

namespace semvtr::server {

using detail::RecorderConfig;
using detail::RecorderResult;
using detail::RouteRecorder;
using nlohmann::json;

std::string_view to_string(Pilot pilot) {
  switch (pilot) {
    case Pilot::none: return "none";
    case Pilot::manual: return "manual";
    case Pilot::autopilot: return "autopilot";
  }
  return "none";
}

std::string_view to_string(CommandSource source) {
  switch (source) {
    case CommandSource::mission: return "mission";
    case CommandSource::manual: return "manual";
    case CommandSource::autopilot: return "autopilot";
    case CommandSource::hover: return "hover";
  }
  return "hover";
}

namespace {

bool is_active(MissionState s) {
  return s == MissionState::teaching || s == MissionState::relocalizing ||
         s == MissionState::repeating;
}

// "16.4 s": a duration for the operator's log.
std::string format_seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f s", s);
  return text;
}

bool airborne(const Telemetry& t) {
  return t.flying_state == FlyingState::hovering || t.flying_state == FlyingState::flying;
}

// The same control loop fault is told to the operator again at most this often.
constexpr auto kFaultReportInterval = std::chrono::seconds(5);

}  // namespace

struct MissionRunner::Pending {
  enum class Kind { teach, repeat } kind;
  std::string name;
  std::shared_ptr<const Route> route;
  Config config;
  Clock::time_point since;
};

struct MissionRunner::Closing {
  std::shared_ptr<RouteRecorder> recorder;
  RouteManifest route;  // as known when it was closed
  std::string why;      // for the log
  std::vector<BlindStretch> blind;
};

MissionRunner::MissionRunner(std::shared_ptr<Vehicle> vehicle, RouteStore& store, PipelineConfig config,
                             std::unique_ptr<SimulatorControl> simulator, std::unique_ptr<MissionObserver> observer)
    : vehicle_(std::move(vehicle)),
      store_(store),
      config_(std::move(config)),
      simulator_(std::move(simulator)),
      observer_(std::move(observer)),
      camera_(vehicle_->camera()),
      description_(vehicle_->describe()),
      mission_(config_.mission),
      telemetry_(vehicle_->telemetry()) {}

MissionRunner::~MissionRunner() { finish_writes(); }

void MissionRunner::finish_writes() {
  std::unique_lock lock(mutex_);
  const std::vector<Closing> closing = closing_;
  lock.unlock();
  for (const auto& c : closing) c.recorder->wait_closed(config_.route_close_timeout);
  lock.lock();
  collect_closed_locked();
  for (const auto& c : closing_) c.recorder->stop();
  closing_.clear();
  if (recorder_) recorder_->stop();  // keyframes queued are written; the route stays unfinished
}

// ---- the control loop's step ---------------------------------------------------------------

void MissionRunner::step(const Frame& frame, const std::vector<Detection>* detections) {
  std::lock_guard lock(mutex_);
  telemetry_ = frame.telemetry;
  if (frame.T_world_body) pose_ = frame.T_world_body;
  start_pending_locked(telemetry_);
  poll_recorder_locked();
  if (!telemetry_.link_ok() && (is_active(mission_.state()) || pending_))
    stop_mission_locked("lost the link to the drone");
  std::optional<Mission::Step> step;
  if (is_active(mission_.state()) && detections) observe_locked(frame, *detections, step);
  choose_command_locked(step);
  report_step_locked(frame, detections, step);
}

void MissionRunner::observe_locked(const Frame& frame, const std::vector<Detection>& detections,
                                   std::optional<Mission::Step>& step) {
  if (mission_.state() == MissionState::teaching && frame.T_world_body && last_pose_)
    teach_length_m_ += std::hypot(frame.T_world_body->x - last_pose_->x,
                                  frame.T_world_body->y - last_pose_->y,
                                  frame.T_world_body->z - last_pose_->z);
  if (frame.T_world_body) last_pose_ = frame.T_world_body;
  step = mission_.observe(frame.timestamp_s, detections, own_state(frame.telemetry, frame.T_world_body));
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
    if (simulator_ && !simulator_->teach_autopilot_active())
      finish_teach_locked("the autopilot reached the end of the teach path");
  } else if (airborne(telemetry_) && !hold_commands_) {
    const bool fresh = manual_allowed_locked() && Clock::now() - stick_time_ < config_.deadman;
    send_command_locked(fresh ? stick_ : VelocityCommand::hover(), fresh ? CommandSource::manual : CommandSource::hover);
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

void MissionRunner::on_fault(const std::string& what) noexcept {
  try {
    std::lock_guard lock(mutex_);
    const std::string reason = "control loop fault: " + what;
    report_fault_locked(reason);
    if (mission_.state() == MissionState::teaching) abort_teach_locked(reason);
    else stop_mission_locked(reason);  // hovers when airborne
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
  last_step_.reset();
  last_match_.reset();
  if (pending_->kind == Pending::Kind::teach) {
    mission_.start_teach(pending_->name, camera_);
    teach_length_m_ = 0;
    last_pose_.reset();
    log("info", "teaching '" + pending_->name + "' (" + std::string(to_string(pilot_)) + " pilot)");
  } else {
    mission_.start_repeat(pending_->route, pending_->config);
    log("info", "repeating '" + pending_->name + "' (" + std::to_string(pending_->route->size()) +
                    " keyframes)");
  }
  pending_.reset();
}

void MissionRunner::send_command_locked(const VelocityCommand& command, CommandSource source) {
  vehicle_->command(command);
  last_command_ = command;
  last_source_ = source;
}

void MissionRunner::finish_teach_locked(const std::string& why) {
  if (pilot_ == Pilot::autopilot && simulator_) simulator_->stop_teach_autopilot();
  end_teach_locked(mission_.finish_teach(), why, json::object());
}

// A fault ends the teach as aborted; every keyframe written before it stays in the route.
void MissionRunner::abort_teach_locked(const std::string& fault) {
  if (pilot_ == Pilot::autopilot && simulator_) simulator_->stop_teach_autopilot();
  const std::string reason =
      "teach aborted: " + fault + "; " + std::to_string(kept_keyframes_locked()) + " keyframes kept";
  end_teach_locked(mission_.abort_teach(reason), "aborted", {{"aborted", reason}});
}

// Keyframes that reach the disk: after a write fault nothing queued is written any more.
std::int64_t MissionRunner::kept_keyframes_locked() const {
  if (!recorder_) return 0;
  return recorder_->written() + (recorder_->fault() ? 0 : recorder_->queued());
}

void MissionRunner::end_teach_locked(const Route& route, const std::string& why, json metadata) {
  auto blind = blind_stretches(route, mission_.config().mission);
  metadata.update(detail::teach_metadata_json(route, pilot_, why, config_.world_name, teach_length_m_, blind));
  close_route_locked(std::move(metadata), why, std::move(blind));
  pilot_ = Pilot::none;
  stick_time_ = {};
  send_command_locked(VelocityCommand::hover(), CommandSource::hover);
}

void MissionRunner::record_keyframe_locked(const Keyframe& keyframe, const cv::Mat& image) {
  if (recorder_->push(keyframe, image)) return;
  abort_teach_locked("cannot queue keyframe " + std::to_string(recorder_->written() + recorder_->queued()) + ": " +
                     std::to_string(recorder_->queued()) + " keyframes are still waiting for the disk");
}

// Each tick: the writer thread's warnings and faults, and the routes it finished closing.
void MissionRunner::poll_recorder_locked() {
  collect_closed_locked();
  if (!recorder_) return;
  for (const auto& warning : recorder_->take_warnings()) log("warn", warning);
  if (route_) route_->keyframe_count = recorder_->written();
  if (const auto fault = recorder_->fault(); fault && mission_.state() == MissionState::teaching)
    abort_teach_locked(*fault);
}

// Hands the route to its writer thread's end of stream; the manifest is reported once written.
void MissionRunner::close_route_locked(json metadata, const std::string& why, std::vector<BlindStretch> blind) {
  if (!recorder_) return;
  recorder_->close(std::move(metadata));
  RouteManifest known = route_.value_or(RouteManifest{});
  known.keyframe_count = recorder_->written();
  closing_.push_back({std::move(recorder_), std::move(known), why, std::move(blind)});
}

void MissionRunner::collect_closed_locked() {
  for (auto it = closing_.begin(); it != closing_.end();) {
    if (!it->recorder->wait_closed(std::chrono::milliseconds(0))) {
      ++it;
      continue;
    }
    report_closed_locked(*it);
    it->recorder->stop();  // its thread has ended: joins at once
    it = closing_.erase(it);
  }
}

void MissionRunner::report_closed_locked(const Closing& c) {
  for (const auto& warning : c.recorder->take_warnings()) log("warn", warning);
  const RecorderResult result = c.recorder->result();
  if (!result.manifest) {
    const std::string fate = store_.exists(c.route.id) ? "its " + std::to_string(result.written) +
                                                             " keyframes on disk are left for recovery"
                                                       : "the route folder is gone";
    log("error", "route " + c.route.id + ": the manifest could not be written (" + result.finish_error.value_or("") +
                     "): " + fate);
    return;
  }
  const RouteManifest& manifest = *result.manifest;
  if (route_ && route_->id == manifest.id) route_ = manifest;
  log("info", "route '" + manifest.name + "' saved as " + manifest.id + ": " +
                  std::to_string(manifest.keyframe_count) + " keyframes (" + c.why + ")");
  for (const auto& b : c.blind)
    log("warn", "route '" + manifest.name + "': almost nothing seen for " + format_seconds(b.to_s - b.from_s) +
                    " after keyframe " + std::to_string(b.after.value) +
                    "; a repeat gets lost there: teach it past more objects");
}

// The manifest of the route closed last, waiting for it without the lock (bounded).
RouteManifest MissionRunner::wait_route_closed(std::unique_lock<std::mutex>& lock) {
  if (closing_.empty()) return route_.value_or(RouteManifest{});
  const Closing last = closing_.back();
  lock.unlock();
  const bool closed = last.recorder->wait_closed(config_.route_close_timeout);
  lock.lock();
  collect_closed_locked();
  const RecorderResult result = last.recorder->result();
  if (result.manifest) return *result.manifest;
  if (!closed)
    log("warn", "route " + last.route.id + ": the disk is slow; its last keyframes and manifest are still being written");
  RouteManifest known = last.route;
  known.keyframe_count = result.written;
  return known;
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

// ---- commands ----------------------------------------------------------------------------

void MissionRunner::ensure_taking_orders_locked() const {
  if (shutting_down_) throw MissionError(MissionError::Kind::unavailable, "the server is shutting down");
}

// Nothing starts on a state the drone has not reported: it might already be flying.
void MissionRunner::ensure_state_known_locked() const {
  if (!telemetry_.link_ok() || telemetry_.flying_state == FlyingState::unknown)
    throw MissionError(MissionError::Kind::conflict,
                       "the drone's link is " + std::string(to_string(telemetry_.link)) +
                           " and its state " + std::string(to_string(telemetry_.flying_state)) +
                           ": wait until the link is connected");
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
    throw MissionError(MissionError::Kind::conflict, "a teach is starting (its route is being created): wait or stop it");
  if (pending_)
    throw MissionError(MissionError::Kind::conflict, "a mission is starting: stop it first");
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

// Outside the lock: the disk work of a new route folder. Its id is in use as soon as chosen.
std::pair<std::string, std::unique_ptr<RouteWriter>> MissionRunner::create_route(const std::string& name) {
  try {
    std::string id = store_.make_id(name);
    {
      std::lock_guard lock(mutex_);
      starting_teach_->route_id = id;  // in use from now on: DELETE refuses it
    }
    auto writer = store_.create(id, name, camera_, to_json(config_.mission));
    return {std::move(id), std::move(writer)};
  } catch (...) {
    std::lock_guard lock(mutex_);
    starting_teach_.reset();
    throw;
  }
}

// The teach waits for the take-off (pending); its route's writer thread starts now.
RouteManifest MissionRunner::start_teach_locked(const std::string& id, const std::string& name, Pilot pilot,
                                                std::unique_ptr<RouteWriter> writer) {
  const RecorderConfig writing{config_.writer_queue_keyframes, config_.writer_queue_image_bytes,
                               config_.thumbnail_width_px, config_.thumbnail_quality};
  recorder_ = std::make_shared<RouteRecorder>(std::move(writer), store_, id, writing);
  recorder_->start();
  RouteManifest manifest;
  manifest.id = id;
  manifest.name = name;
  manifest.created_utc = detail::utc_now_iso8601();
  manifest.camera = camera_;
  route_ = manifest;
  pilot_ = pilot;
  pending_ = std::make_unique<Pending>(Pending{Pending::Kind::teach, name, nullptr, {}, Clock::now()});
  if (pilot == Pilot::autopilot)
    simulator_->start_teach_autopilot();  // puts the drone hovering at the start of the path
  else if (!airborne(telemetry_))
    vehicle_->takeoff();
  hold_commands_ = false;
  return manifest;
}

// A route created for a teach that then could not start: removed, not left as an empty route.
void MissionRunner::discard_new_route(std::unique_ptr<RouteWriter> writer, const std::string& route_id) noexcept {
  writer.reset();  // closes keyframes.bin and its lock first
  try {
    store_.remove(route_id);
  } catch (const std::exception& e) {
    log_fault("route " + route_id + ", created for a teach that did not start, could not be removed: " + e.what());
  }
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

void MissionRunner::repeat(const std::string& route_id, const std::optional<std::string>& profile,
                      const json& patch) {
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
    throw MissionError(e.kind == StoreError::Kind::not_found ? MissionError::Kind::not_found
                                                             : MissionError::Kind::conflict,
                       e.what());
  }
  if (loaded.route.keyframes.empty())
    throw MissionError(MissionError::Kind::conflict, "route " + route_id + " has no keyframes");
  std::lock_guard lock(mutex_);
  ensure_idle_locked();
  route_ = loaded.manifest;
  pilot_ = Pilot::none;
  auto route = std::make_shared<const Route>(std::move(loaded.route));
  pending_ = std::make_unique<Pending>(
      Pending{Pending::Kind::repeat, loaded.manifest.name, std::move(route), config, Clock::now()});
  if (!airborne(telemetry_)) vehicle_->takeoff();
  hold_commands_ = false;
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
  stop_mission_safely_locked("landing");
  hold_commands_ = true;  // no hover commands fighting the landing
  vehicle_->land();
  log("info", "landing requested");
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
    throw MissionError(MissionError::Kind::conflict,
                       "manual piloting is not possible while " +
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

bool MissionRunner::manual_allowed_locked() const {
  const MissionState s = mission_.state();
  return !pending_ && airborne(telemetry_) &&
         (!is_active(s) || (s == MissionState::teaching && pilot_ == Pilot::manual));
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
    if (telemetry_.flying_state != FlyingState::landed &&
        telemetry_.flying_state != FlyingState::emergency) {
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
  if (pending_) s.starting = pending_->kind == Pending::Kind::teach ? "teach" : "repeat";
  else if (starting_teach_) s.starting = "teach";
  s.route = route_;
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
