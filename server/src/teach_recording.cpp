// The mission runner's route being taught: keyframes queued to its writer thread, the manifest's
// metadata when the teach ends, and the routes still being closed, reported once written.

#include <cstdio>

#include "detail/mission_runner_parts.hpp"
#include "detail/wire_codec.hpp"
#include "semvtr/server/mission_runner.hpp"

namespace semvtr::server {

using detail::airborne;
using detail::RecorderConfig;
using detail::RecorderResult;
using detail::RouteRecorder;
using nlohmann::json;

namespace {

// "16.4 s": a duration for the operator's log.
std::string format_seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f s", s);
  return text;
}

}  // namespace

// Outside the lock: the disk work of a new route folder. Its id is in use as soon as chosen.
std::pair<std::string, std::unique_ptr<RouteWriter>> MissionRunner::create_route(const std::string& name) {
  try {
    std::string id = store_.make_id(name);
    {
      std::lock_guard lock(mutex_);
      starting_teach_->route_id = id;  // in use from now on: DELETE refuses it
    }
    auto writer = store_.create(id, name, camera_, to_json(config_.mission));
    observer_->on_routes_changed("created", id);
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
    simulator_->start_autopilot();  // puts the drone hovering at the start of the path
  else if (!airborne(telemetry_))
    vehicle_->takeoff();
  hold_commands_ = false;
  return manifest;
}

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

void MissionRunner::finish_teach_locked(const std::string& why) {
  if (pilot_ == Pilot::autopilot && simulator_) simulator_->stop_autopilot();
  end_teach_locked(mission_.finish_teach(), why, json::object());
}

// A fault ends the teach as aborted; every keyframe written before it stays in the route.
void MissionRunner::abort_teach_locked(const std::string& fault) {
  if (pilot_ == Pilot::autopilot && simulator_) simulator_->stop_autopilot();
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
  end_flight_locked();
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
    const std::string fate = store_.exists(c.route.id)
                                 ? "its " + std::to_string(result.written) + " keyframes on disk are left for recovery"
                                 : "the route folder is gone";
    log("error", "route " + c.route.id + ": the manifest could not be written (" + result.finish_error.value_or("") +
                     "): " + fate);
    return;
  }
  const RouteManifest& manifest = *result.manifest;
  if (route_ && route_->id == manifest.id) route_ = manifest;
  log("info", "route '" + manifest.name + "' saved as " + manifest.id + ": " + std::to_string(manifest.keyframe_count) +
                  " keyframes (" + c.why + ")");
  observer_->on_routes_changed("saved", manifest.id);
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
    log("warn",
        "route " + last.route.id + ": the disk is slow; its last keyframes and manifest are still being written");
  RouteManifest known = last.route;
  known.keyframe_count = result.written;
  return known;
}

// A route created for a teach that then could not start: removed, not left as an empty route.
void MissionRunner::discard_new_route(std::unique_ptr<RouteWriter> writer, const std::string& route_id) noexcept {
  writer.reset();  // closes keyframes.bin and its lock first
  try {
    store_.remove(route_id);
    observer_->on_routes_changed("deleted", route_id);
  } catch (const std::exception& e) {
    log_fault("route " + route_id + ", created for a teach that did not start, could not be removed: " + e.what());
  }
}

}  // namespace semvtr::server
