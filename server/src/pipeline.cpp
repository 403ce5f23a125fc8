#include "semvtr/server/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "detail/wire_codec.hpp"
#include "detail/route_recorder.hpp"
#include "detail/video_encoder.hpp"
#include "semvtr/core/similarity.hpp"

namespace semvtr::server {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string_view to_string(Pilot pilot) {
  switch (pilot) {
    case Pilot::none: return "none";
    case Pilot::manual: return "manual";
    case Pilot::autopilot: return "autopilot";
  }
  return "none";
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

// A control loop fault that repeats at once (e.g. a vehicle that keeps throwing) must not spin.
constexpr auto kFaultPause = std::chrono::milliseconds(20);
// The same fault is told to the operator again at most this often.
constexpr auto kFaultReportInterval = std::chrono::seconds(5);

}  // namespace

struct Pipeline::Pending {
  enum class Kind { teach, repeat } kind;
  std::string name;
  std::shared_ptr<const Route> route;
  Config config;
  Clock::time_point since;
};

struct Pipeline::Rates {
  detail::RateGate state, telemetry, pose, control, vision;
};

struct Pipeline::Closing {
  std::shared_ptr<detail::RouteRecorder> recorder;
  RouteManifest route;  // as known when it was closed
  std::string why;      // for the log
  std::vector<BlindStretch> blind;
};

Pipeline::Pipeline(std::shared_ptr<Vehicle> vehicle, RouteStore& store, Hub& hub,
                   PipelineConfig config, std::unique_ptr<SimulatorControl> simulator,
                   FrameDetector detector)
    : vehicle_(std::move(vehicle)),
      store_(store),
      hub_(hub),
      config_(std::move(config)),
      simulator_(std::move(simulator)),
      detector_(std::move(detector)),
      camera_(vehicle_->camera()),
      description_(vehicle_->describe()),
      mission_(config_.mission),
      rates_(std::make_unique<Rates>()),
      video_(std::make_unique<detail::VideoEncoder>(hub, detail::VideoEncoder::Config{config_.video_fps, config_.jpeg_quality})) {
  rates_->state.hz = config_.state_hz;
  rates_->telemetry.hz = config_.telemetry_hz;
  rates_->pose.hz = config_.pose_hz;
  rates_->control.hz = config_.control_hz;
  rates_->vision.hz = config_.vision_hz;
  telemetry_ = vehicle_->telemetry();
}

Pipeline::~Pipeline() {
  stop();
  finish_writes();
}

void Pipeline::start() {
  if (running_.exchange(true)) return;
  video_->start();
  thread_ = std::thread([this] { run(); });
}

void Pipeline::stop() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
  video_->stop();
  finish_writes();
}

// Waits (bounded) for the routes being closed, then joins every writer thread.
void Pipeline::finish_writes() {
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

// The thread boundary: a fault in a tick stops the mission and hovers, and the loop carries on.
void Pipeline::run() {
  while (running_) {
    try {
      tick(vehicle_->next_frame(config_.frame_timeout));
      continue;
    } catch (const std::exception& e) {
      on_tick_fault(e.what());
    } catch (...) {
      on_tick_fault("an exception that is not a std::exception");
    }
    std::this_thread::sleep_for(kFaultPause);
  }
}

void Pipeline::on_tick_fault(const std::string& what) noexcept {
  try {
    std::lock_guard lock(mutex_);
    const std::string reason = "control loop fault: " + what;
    const auto now = Clock::now();
    if (reason != fault_report_.what || now - fault_report_.at > kFaultReportInterval) {
      const int repeats = std::exchange(fault_report_.repeats, 0);
      log_fault(reason + (repeats > 0 ? " (" + std::to_string(repeats) + " more faults since the last report)" : ""));
      fault_report_.what = reason;
      fault_report_.at = now;
    } else {
      ++fault_report_.repeats;
    }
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

void Pipeline::log_fault(const std::string& message) noexcept {
  try {
    log("error", message);
  } catch (const std::exception& e) {
    std::cerr << "semvtr serve: error: " << message << " (the operator's log failed: " << e.what() << ")\n";
  }
}

void Pipeline::record_tick(Clock::time_point start) {
  std::lock_guard lock(stats_mutex_);
  constexpr std::size_t kKeep = 4096;
  const auto busy = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  if (last_tick_) {
    stats_.periods_ms.push_back(std::chrono::duration<double, std::milli>(start - *last_tick_).count());
    stats_.busy_ms.push_back(busy);
    if (stats_.periods_ms.size() > kKeep) {
      stats_.periods_ms.erase(stats_.periods_ms.begin());
      stats_.busy_ms.erase(stats_.busy_ms.begin());
    }
  }
  ++stats_.ticks;
  last_tick_ = start;
}

TickStats Pipeline::tick_stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

void Pipeline::tick(std::optional<Frame> frame) {
  const auto start = Clock::now();
  if (!frame) {
    Frame idle;  // no frame: still enforce the deadman and start pending missions
    idle.telemetry = vehicle_->telemetry();
    std::lock_guard lock(mutex_);
    process_locked(idle, nullptr);
    return;
  }
  std::optional<std::vector<Detection>> detected;
  const std::vector<Detection>* detections = nullptr;
  if (frame->detections) {
    detections = &*frame->detections;
  } else if (detector_.detect && !frame->image.empty()) {
    detector_used_ = true;
    detected = detector_.detect(*frame);  // outside the lock
    if (detected) detections = &*detected;
  }
  {
    std::lock_guard lock(mutex_);
    process_locked(*frame, detections);
  }
  video_->offer(frame->image, detections);
  record_tick(start);
}

void Pipeline::process_locked(const Frame& frame, const std::vector<Detection>* detections) {
  telemetry_ = frame.telemetry;
  if (frame.T_world_body) pose_ = frame.T_world_body;
  start_pending_locked(telemetry_);
  poll_recorder_locked();
  if (!telemetry_.link_ok() && (is_active(mission_.state()) || pending_))
    stop_mission_locked("lost the link to the drone");

  std::optional<Mission::Step> step;
  if (is_active(mission_.state()) && detections) {
    if (mission_.state() == MissionState::teaching && frame.T_world_body && last_pose_)
      teach_length_m_ += std::hypot(frame.T_world_body->x - last_pose_->x,
                                    frame.T_world_body->y - last_pose_->y,
                                    frame.T_world_body->z - last_pose_->z);
    if (frame.T_world_body) last_pose_ = frame.T_world_body;
    step = mission_.observe(frame.timestamp_s, *detections, own_state(frame.telemetry, frame.T_world_body));
    if (step->keyframe && recorder_) record_keyframe_locked(*step->keyframe, frame.image);
    last_step_ = step;
    if (step->repeat && step->repeat->match) last_match_ = step->repeat->match;
  }

  const MissionState state = mission_.state();
  if (state == MissionState::relocalizing || state == MissionState::repeating) {
    send_command_locked(step ? step->command : last_command_, Source::mission);
  } else if (state == MissionState::teaching && pilot_ == Pilot::autopilot) {
    last_source_ = Source::autopilot;
    if (simulator_ && !simulator_->teach_autopilot_active())
      finish_teach_locked("the autopilot reached the end of the teach path");
  } else if (airborne(telemetry_) && !hold_commands_) {
    const bool fresh = manual_allowed_locked() && Clock::now() - stick_time_ < config_.deadman;
    send_command_locked(fresh ? stick_ : VelocityCommand::hover(), fresh ? Source::manual : Source::hover);
  }
  publish_locked(frame, detections, step);
}

void Pipeline::start_pending_locked(const Telemetry& telemetry) {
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

void Pipeline::send_command_locked(const VelocityCommand& command, Source source) {
  vehicle_->command(command);
  last_command_ = command;
  last_source_ = source;
}

void Pipeline::finish_teach_locked(const std::string& why) {
  if (pilot_ == Pilot::autopilot && simulator_) simulator_->stop_teach_autopilot();
  end_teach_locked(mission_.finish_teach(), why, json::object());
}

// A fault ends the teach as aborted; every keyframe written before it stays in the route.
void Pipeline::abort_teach_locked(const std::string& fault) {
  if (pilot_ == Pilot::autopilot && simulator_) simulator_->stop_teach_autopilot();
  const std::string reason =
      "teach aborted: " + fault + "; " + std::to_string(kept_keyframes_locked()) + " keyframes kept";
  end_teach_locked(mission_.abort_teach(reason), "aborted", {{"aborted", reason}});
}

// Keyframes that reach the disk: after a write fault nothing queued is written any more.
std::int64_t Pipeline::kept_keyframes_locked() const {
  if (!recorder_) return 0;
  return recorder_->written() + (recorder_->fault() ? 0 : recorder_->queued());
}

void Pipeline::end_teach_locked(const Route& route, const std::string& why, json metadata) {
  auto blind = blind_stretches(route, mission_.config().mission);
  metadata.update(detail::teach_metadata_json(route, pilot_, why, config_.world_name, teach_length_m_, blind));
  close_route_locked(std::move(metadata), why, std::move(blind));
  pilot_ = Pilot::none;
  stick_time_ = {};
  send_command_locked(VelocityCommand::hover(), Source::hover);
}

void Pipeline::record_keyframe_locked(const Keyframe& keyframe, const cv::Mat& image) {
  if (recorder_->push(keyframe, image)) return;
  abort_teach_locked("cannot queue keyframe " + std::to_string(recorder_->written() + recorder_->queued()) + ": " +
                     std::to_string(recorder_->queued()) + " keyframes are still waiting for the disk");
}

// Each tick: the writer thread's warnings and faults, and the routes it finished closing.
void Pipeline::poll_recorder_locked() {
  collect_closed_locked();
  if (!recorder_) return;
  for (const auto& warning : recorder_->take_warnings()) log("warn", warning);
  if (route_) route_->keyframe_count = recorder_->written();
  if (const auto fault = recorder_->fault(); fault && mission_.state() == MissionState::teaching)
    abort_teach_locked(*fault);
}

// Hands the route to its writer thread's end of stream; the manifest is reported once written.
void Pipeline::close_route_locked(json metadata, const std::string& why, std::vector<BlindStretch> blind) {
  if (!recorder_) return;
  recorder_->close(std::move(metadata));
  RouteManifest known = route_.value_or(RouteManifest{});
  known.keyframe_count = recorder_->written();
  closing_.push_back({std::move(recorder_), std::move(known), why, std::move(blind)});
}

void Pipeline::collect_closed_locked() {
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

void Pipeline::report_closed_locked(const Closing& c) {
  for (const auto& warning : c.recorder->take_warnings()) log("warn", warning);
  const detail::RecorderResult result = c.recorder->result();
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
RouteManifest Pipeline::wait_route_closed(std::unique_lock<std::mutex>& lock) {
  if (closing_.empty()) return route_.value_or(RouteManifest{});
  const Closing last = closing_.back();
  lock.unlock();
  const bool closed = last.recorder->wait_closed(config_.route_close_timeout);
  lock.lock();
  collect_closed_locked();
  const detail::RecorderResult result = last.recorder->result();
  if (result.manifest) return *result.manifest;
  if (!closed)
    log("warn", "route " + last.route.id + ": the disk is slow; its last keyframes and manifest are still being written");
  RouteManifest known = last.route;
  known.keyframe_count = result.written;
  return known;
}

void Pipeline::stop_mission_locked(const std::string& reason) {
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
  if (airborne(telemetry_)) send_command_locked(VelocityCommand::hover(), Source::hover);
}

// For land, emergency and shutdown: whatever fails here, their own action still goes out.
void Pipeline::stop_mission_safely_locked(const std::string& reason) noexcept {
  try {
    stop_mission_locked(reason);
  } catch (const std::exception& e) {
    log_fault("stopping the mission (" + reason + ") failed: " + e.what());
  }
}

// ---- commands ----------------------------------------------------------------------------

void Pipeline::ensure_taking_orders_locked() const {
  if (shutting_down_) throw MissionError(MissionError::Kind::unavailable, "the server is shutting down");
}

// Nothing starts on a state the drone has not reported: it might already be flying.
void Pipeline::ensure_state_known_locked() const {
  if (!telemetry_.link_ok() || telemetry_.flying_state == FlyingState::unknown)
    throw MissionError(MissionError::Kind::conflict,
                       "the drone's link is " + std::string(to_string(telemetry_.link)) +
                           " and its state " + std::string(to_string(telemetry_.flying_state)) +
                           ": wait until the link is connected");
}

void Pipeline::ensure_idle_locked() const {
  ensure_taking_orders_locked();
  ensure_no_mission_locked();
  ensure_state_known_locked();
  if (telemetry_.flying_state == FlyingState::emergency)
    throw MissionError(MissionError::Kind::conflict,
                       simulator_ ? "the drone is in emergency: reset the simulator (POST /api/sim/reset)"
                                  : "the drone is in emergency: it must be restarted on the ground");
}

void Pipeline::ensure_no_mission_locked() const {
  if (starting_teach_)
    throw MissionError(MissionError::Kind::conflict, "a teach is starting (its route is being created): wait or stop it");
  if (pending_)
    throw MissionError(MissionError::Kind::conflict, "a mission is starting: stop it first");
  if (is_active(mission_.state()))
    throw MissionError(MissionError::Kind::conflict,
                       "the mission is " + std::string(to_string(mission_.state())) + ": stop it first");
}

void Pipeline::ensure_can_teach_locked(Pilot pilot) const {
  ensure_idle_locked();
  if (pilot == Pilot::autopilot && !simulator_)
    throw MissionError(MissionError::Kind::conflict, "the teach autopilot needs the simulator (--drone sim)");
}

// The route folder is created (mkdir, writes, fsyncs) outside the lock, so that a slow disk
// never stalls the control loop; starting_teach_ keeps other missions out meanwhile, and a stop
// meanwhile cancels the teach before it takes off.
RouteManifest Pipeline::teach(const std::string& name, Pilot pilot) {
  {
    std::lock_guard lock(mutex_);
    ensure_can_teach_locked(pilot);
    starting_teach_.emplace();
  }
  std::unique_ptr<RouteWriter> writer;
  std::string id;
  try {
    id = store_.make_id(name);
    {
      std::lock_guard lock(mutex_);
      starting_teach_->route_id = id;  // in use from now on: DELETE refuses it
    }
    writer = store_.create(id, name, camera_, to_json(config_.mission));
  } catch (...) {
    std::lock_guard lock(mutex_);
    starting_teach_.reset();
    throw;
  }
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
  detail::RecorderConfig writing{config_.writer_queue_keyframes, config_.writer_queue_image_bytes,
                                 config_.thumbnail_width_px, config_.thumbnail_quality};
  recorder_ = std::make_shared<detail::RouteRecorder>(std::move(writer), store_, id, writing);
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
void Pipeline::discard_new_route(std::unique_ptr<RouteWriter> writer, const std::string& route_id) noexcept {
  writer.reset();  // closes keyframes.bin and its lock first
  try {
    store_.remove(route_id);
  } catch (const std::exception& e) {
    log_fault("route " + route_id + ", created for a teach that did not start, could not be removed: " + e.what());
  }
}

RouteManifest Pipeline::stop_teach() {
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

void Pipeline::repeat(const std::string& route_id, const std::optional<std::string>& profile,
                      const json& patch) {
  if (!is_valid_route_id(route_id))
    throw MissionError(MissionError::Kind::bad_request, "route: '" + route_id + "' is not a valid route id");
  Config config = config_.mission;
  try {
    if (profile) config = Config::named(*profile);
    if (!patch.is_null() && !patch.empty()) config = apply_config_patch(config, patch);
  } catch (const std::invalid_argument& e) {
    throw MissionError(MissionError::Kind::bad_request, std::string("config: ") + e.what());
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

void Pipeline::stop_mission(const std::string& reason) {
  std::lock_guard lock(mutex_);
  stop_mission_locked(reason);
}

void Pipeline::takeoff() {
  std::lock_guard lock(mutex_);
  ensure_taking_orders_locked();
  ensure_state_known_locked();
  if (telemetry_.flying_state == FlyingState::emergency)
    throw MissionError(MissionError::Kind::conflict, "the drone is in emergency");
  hold_commands_ = false;
  vehicle_->takeoff();
  log("info", "take-off requested");
}

void Pipeline::land() {
  std::lock_guard lock(mutex_);
  stop_mission_safely_locked("landing");
  hold_commands_ = true;  // no hover commands fighting the landing
  vehicle_->land();
  log("info", "landing requested");
}

void Pipeline::emergency() {
  vehicle_->emergency();  // first, without waiting for the lock
  std::lock_guard lock(mutex_);
  hold_commands_ = true;
  stop_mission_safely_locked("emergency");
  log("error", "EMERGENCY: motors cut");
}

void Pipeline::stick(const VelocityCommand& command) {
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

void Pipeline::reset_simulator() {
  if (!simulator_) throw MissionError(MissionError::Kind::not_found, "there is no simulator");
  std::lock_guard lock(mutex_);
  ensure_taking_orders_locked();
  ensure_no_mission_locked();  // also the way out of a simulated crash
  simulator_->reset_to_start();
  hold_commands_ = false;
  log("info", "simulator reset: hovering at the start of the teach path");
}

bool Pipeline::manual_allowed_locked() const {
  const MissionState s = mission_.state();
  return !pending_ && airborne(telemetry_) &&
         (!is_active(s) || (s == MissionState::teaching && pilot_ == Pilot::manual));
}

bool Pipeline::route_in_use(const std::string& route_id) const {
  std::lock_guard lock(mutex_);
  if (starting_teach_ && starting_teach_->route_id == route_id) return true;
  return route_ && route_->id == route_id && (pending_ || is_active(mission_.state()));
}

void Pipeline::shutdown_flight(std::chrono::milliseconds timeout) {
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

// ---- status and streams ------------------------------------------------------------------

json Pipeline::status() const {
  std::lock_guard lock(mutex_);
  return status_locked();
}

json Pipeline::status_locked() const {
  return detail::status_json(snapshot_locked(), detector_stats());
}

detail::MissionSnapshot Pipeline::snapshot_locked() const {
  detail::MissionSnapshot s;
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

std::optional<DetectorStats> Pipeline::detector_stats() const {
  if (!detector_used_ || !detector_.stats) return std::nullopt;
  return detector_.stats();
}

void Pipeline::publish(Channel channel, const char* type, const json& body) {
  hub_.publish(channel, detail::dump(detail::message(type, body)));
}

void Pipeline::log(const std::string& level, const std::string& message) {
  std::clog << "semvtr serve: " << level << ": " << message << "\n";
  publish(Channel::log, "log", detail::log_json(level, message));
}

std::string_view Pipeline::source_name(Source source) {
  switch (source) {
    case Source::mission: return "mission";
    case Source::manual: return "manual";
    case Source::autopilot: return "autopilot";
    case Source::hover: return "hover";
  }
  return "hover";
}

void Pipeline::publish_locked(const Frame& frame, const std::vector<Detection>* detections,
                              const std::optional<Mission::Step>& step) {
  const auto now = Clock::now();
  const MissionState state = mission_.state();
  const bool changed = state != published_state_ || mission_.reason() != published_reason_;
  if (changed) {
    if (state == MissionState::finished || state == MissionState::aborted)
      log(state == MissionState::finished ? "info" : "warn",
          "mission " + std::string(to_string(state)) + (mission_.reason().empty() ? "" : ": " + mission_.reason()));
    published_state_ = state;
    published_reason_ = mission_.reason();
  }
  if (rates_->state.due(now) || changed) publish(Channel::state, "state", status_locked());
  if (rates_->telemetry.due(now))
    publish(Channel::telemetry, "telemetry", detail::telemetry_message_json(telemetry_, detector_stats()));
  if (frame.T_world_body && rates_->pose.due(now)) {
    publish(Channel::pose, "pose", detail::pose_message_json(*frame.T_world_body, frame.timestamp_s));
  }
  if (rates_->control.due(now)) {
    const bool repeat = last_source_ == Source::mission && last_step_ && last_step_->repeat;
    publish(Channel::control, "control",
            detail::control_json(source_name(last_source_), last_command_, repeat ? &last_step_->repeat->control : nullptr));
  }
  if (!detections || !rates_->vision.due(now)) return;
  publish(Channel::detections, "detections",
          detail::detections_json(frame.timestamp_s, camera_, *detections, mission_.config().filter));
  const Repeater* repeater = mission_.repeater();
  if (!step || !step->repeat || !repeater || !route_) return;
  json match = detail::match_json(*step->repeat, repeater->route(), route_->id, mission_.config().similarity);
  match["frame_t"] = frame.timestamp_s;
  publish(Channel::match, "match", match);
  publish(Channel::heatmap, "heatmap",
          detail::heatmap_json(repeater->matcher().heatmap(config_.heatmap_max_rows), repeater->route().size()));
}

}  // namespace semvtr::server
