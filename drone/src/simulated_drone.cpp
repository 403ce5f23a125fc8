#include "semvtr/drone/simulated_drone.hpp"

#include <cmath>
#include <stdexcept>

#include "semvtr/drone/repeat_start.hpp"

namespace semvtr {
namespace {

Simulator make_simulator(const World& world, const SimulatedDroneOptions& options) {
  Simulator sim(world, options.seed);
  if (options.start) sim.reset(*options.start, FlyingState::landed);
  return sim;
}

}  // namespace

SimulatedDrone::SimulatedDrone(World world, SimulatedDroneOptions options)
    : world_(std::move(world)),
      options_(options),
      rate_hz_(options.rate_hz > 0 ? options.rate_hz : world_.detector.rate_hz),
      sim_(make_simulator(world_, options_)) {
  if (!(options_.time_scale > 0)) throw std::invalid_argument("SimulatedDrone: time_scale must be positive");
  if (options_.max_queued_frames == 0) throw std::invalid_argument("SimulatedDrone: max_queued_frames must be >= 1");
  if (!options_.model_detections && !options_.render_images)
    throw std::invalid_argument("SimulatedDrone: without model_detections the frames need render_images");
}

SimulatedDrone::~SimulatedDrone() { stop(); }

void SimulatedDrone::start() {
  std::lock_guard lock(mutex_);
  if (running_) return;
  running_ = true;
  stopping_ = false;
  closed_ = false;
  thread_ = std::thread([this] { run(); });
}

void SimulatedDrone::stop() {
  std::thread thread;
  {
    std::lock_guard lock(mutex_);
    if (!running_) return;
    stopping_ = true;
    closed_ = true;
    thread = std::move(thread_);
  }
  wake_.notify_all();
  frame_ready_.notify_all();
  thread.join();
  std::lock_guard lock(mutex_);
  running_ = false;
}

bool SimulatedDrone::running() const {
  std::lock_guard lock(mutex_);
  return running_ && !stopping_;
}

void SimulatedDrone::run() {
  using clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<clock::duration>(
      std::chrono::duration<double>(1.0 / (rate_hz_ * options_.time_scale)));
  auto next = clock::now();
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    tick(clock::now());
    next += period;
    // After a stall (debugger, overloaded machine) resume from now rather than catching up.
    if (next < clock::now()) next = clock::now();
    wake_.wait_until(lock, next, [this] { return stopping_; });
  }
}

// Called with the lock held.
void SimulatedDrone::tick(std::chrono::steady_clock::time_point now) {
  VelocityCommand cmd = now - command_at_ <= options_.command_timeout ? command_ : VelocityCommand::hover();
  if (autopilot_flying_) {
    cmd = autopilot_->command(sim_.pose());
    if (autopilot_->finished() || sim_.failure()) autopilot_flying_ = false;
  }
  sim_.step(cmd, 1.0 / rate_hz_);
  in_flight_.push_back(sim_.frame(options_.render_images));
  if (!options_.model_detections) in_flight_.back().detections.reset();
  // The camera's latency: a frame reaches the caller that many ticks later, with the telemetry of
  // then (the drone's navdata does not wait for the video), the picture and pose of its exposure.
  const auto delay = static_cast<std::size_t>(std::ceil(world_.camera.latency_ms / 1000.0 * rate_hz_ - 1e-9));
  if (in_flight_.size() <= delay) return;
  frames_.push_back(std::move(in_flight_.front()));
  in_flight_.pop_front();
  frames_.back().timestamp_s = sim_.time_s();
  frames_.back().telemetry = sim_.telemetry();
  while (frames_.size() > options_.max_queued_frames) frames_.pop_front();
  frame_ready_.notify_one();
}

void SimulatedDrone::takeoff() {
  std::lock_guard lock(mutex_);
  sim_.takeoff();
}

void SimulatedDrone::land() {
  std::lock_guard lock(mutex_);
  autopilot_flying_ = false;
  sim_.land();
}

void SimulatedDrone::emergency() {
  std::lock_guard lock(mutex_);
  autopilot_flying_ = false;
  sim_.emergency();
}

void SimulatedDrone::command(const VelocityCommand& command) {
  std::lock_guard lock(mutex_);
  command_ = command;
  command_at_ = std::chrono::steady_clock::now();
}

std::optional<Frame> SimulatedDrone::next_frame(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  if (!frame_ready_.wait_for(lock, timeout, [this] { return !frames_.empty() || closed_; })) return std::nullopt;
  if (frames_.empty()) return std::nullopt;  // closed
  Frame f = std::move(frames_.front());
  frames_.pop_front();
  return f;
}

Telemetry SimulatedDrone::telemetry() const {
  std::lock_guard lock(mutex_);
  return sim_.telemetry();
}

CameraSize SimulatedDrone::camera() const { return {world_.camera.width_px, world_.camera.height_px}; }

std::string SimulatedDrone::describe() const {
  return "simulator (" + (world_.name.empty() ? world_.source : world_.name) + ")";
}

void SimulatedDrone::reset(const Pose& start, FlyingState state) {
  std::lock_guard lock(mutex_);
  reset_locked(start, state);
}

void SimulatedDrone::reset_locked(const Pose& start, FlyingState state) {
  autopilot_flying_ = false;
  autopilot_.reset();
  command_ = VelocityCommand::hover();
  frames_.clear();
  in_flight_.clear();
  sim_.reset(start, state);
}

Pose SimulatedDrone::reset_to_repeat_start() {
  std::lock_guard lock(mutex_);
  const Pose start = sample_repeat_start(world_, sim_.random());
  reset_locked(start, FlyingState::hovering);
  return start;
}

void SimulatedDrone::reset_to_start() { reset(teach_start_pose(world_.teach), FlyingState::hovering); }

void SimulatedDrone::start_autopilot() {
  std::lock_guard lock(mutex_);
  autopilot_.emplace(world_);
  sim_.reset(autopilot_->start_pose(), FlyingState::hovering);
  frames_.clear();
  in_flight_.clear();
  autopilot_flying_ = true;
}

void SimulatedDrone::stop_autopilot() {
  std::lock_guard lock(mutex_);
  autopilot_flying_ = false;
  command_ = VelocityCommand::hover();
}

bool SimulatedDrone::autopilot_active() const {
  std::lock_guard lock(mutex_);
  return autopilot_flying_;
}

std::optional<double> SimulatedDrone::autopilot_progress_m() const {
  std::lock_guard lock(mutex_);
  if (!autopilot_) return std::nullopt;
  return autopilot_->progress_m();
}

Pose SimulatedDrone::ground_truth() const {
  std::lock_guard lock(mutex_);
  return sim_.pose();
}

std::optional<std::string> SimulatedDrone::failure() const {
  std::lock_guard lock(mutex_);
  return sim_.failure();
}

double SimulatedDrone::time_s() const {
  std::lock_guard lock(mutex_);
  return sim_.time_s();
}

}  // namespace semvtr
