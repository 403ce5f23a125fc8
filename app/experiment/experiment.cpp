#include "experiment.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <opencv2/core/utility.hpp>

#include "experiment/frame_pool.hpp"
#include "semvtr/core/angles.hpp"
#include "semvtr/core/mission.hpp"
#include "semvtr/core/seed_mix.hpp"
#include "semvtr/drone/repeat_start.hpp"
#include "semvtr/drone/simulator.hpp"
#include "semvtr/drone/teach_path.hpp"
#include "semvtr/storage/flight_store.hpp"

namespace semvtr::experiment {
namespace {

constexpr int kHeatmapRows = 120;  // a trial's recorded heatmap: rows as the server's live panel

// Progress along the taught path of the true pose: acquired at the earliest stretch of the path
// (from the last progress on) that the vehicle is near, since a repeat goes on from where it is
// and where the path passes a place twice the earlier pass is next; then followed locally, so a
// route passing a place twice is measured in order. Far off the path it is acquired anew.
class PathProgress {
 public:
  explicit PathProgress(const TeachPath& path) : path_(path) {}
  void update(const Pose& p) {
    const Point2 xy{p.x, p.y};
    if (tracking_) {
      const auto pr = path_.project(xy, std::max(0.0, s_ - 0.5), std::min(path_.length_m(), s_ + 1.0));
      if (std::abs(pr.lateral_m) <= kFar_m) {
        s_ = pr.s;
        return;
      }
      tracking_ = false;
    }
    for (double a = std::max(0.0, s_ - 0.5); a < path_.length_m() && !tracking_; a += kStretch_m) {
      const auto pr = path_.project(xy, a, std::min(path_.length_m(), a + kStretch_m));
      if (std::abs(pr.lateral_m) < kNear_m) tracking_ = true, s_ = pr.s;
    }
  }
  double fraction() const { return s_ / std::max(1e-9, path_.length_m()); }
  // On the last stretch of the path, not on an earlier pass by the same place.
  bool at_end() const { return s_ >= path_.length_m() - kEnd_m; }

 private:
  static constexpr double kStretch_m = 1.0, kNear_m = 0.75, kFar_m = 1.5, kEnd_m = 1.5;
  const TeachPath& path_;
  bool tracking_ = false;
  double s_ = 0;
};

// What the vehicle reports of itself: its heading and altitude; the true pose only while teaching
// (for the figures), never to the repeat.
VehicleState own_state(const Simulator& sim, bool with_pose) {
  return own_state(sim.telemetry(), with_pose ? std::optional<Pose>(sim.pose()) : std::nullopt);
}

nlohmann::json pose_json(const Pose& p) { return {{"x", p.x}, {"y", p.y}, {"z", p.z}, {"yaw_deg", rad_to_deg(p.yaw)}}; }

void log_tick(std::ostream& log, double t, const Pose& pose, double heading_rad, const Mission::Step& step) {
  nlohmann::json j = {
      {"t", t}, {"pose", pose_json(pose)}, {"heading_deg", rad_to_deg(heading_rad)}, {"state", to_string(step.state)}};
  j["command"] = {{"forward", step.command.forward},
                  {"lateral", step.command.lateral},
                  {"vertical", step.command.vertical},
                  {"yaw_rate", step.command.yaw_rate}};
  if (step.repeat) {
    const auto& r = *step.repeat;
    j["localized"] = r.localized;
    j["keyframe"] = r.keyframe ? nlohmann::json(r.keyframe->value) : nlohmann::json();
    j["objects"] = r.scene.objects.size();
    j["theta_funnel"] = r.control.theta_funnel;
    j["theta_virtual"] = r.control.theta_virtual;
    if (r.control.lateral.valid)
      j["lateral"] = {{"right_m", r.control.lateral.right_m},
                      {"objects", r.control.lateral.objects},
                      {"heading_error_deg", rad_to_deg(r.control.lateral.heading_error_rad)},
                      {"heading_error_weight_m2", r.control.lateral.heading_error_weight_m2}};
    if (r.match && r.observation) {
      auto& scene = j["scene"] = nlohmann::json::array();  // what the matcher saw
      for (const auto& o : r.scene.objects)
        scene.push_back(
            {{"class", o.class_name},
             {"box", {std::lround(o.box.x1), std::lround(o.box.y1), std::lround(o.box.x2), std::lround(o.box.y2)}}});
      j["match"] = {{"index", r.match->index.value},   {"score", r.match->score},
                    {"velocity", r.match->velocity},   {"margin", std::min(r.match->margin, 1e9)},
                    {"localized", r.match->localized}, {"local", r.match->local}};
    }
    if (r.end_scale) j["end_scale"] = *r.end_scale;
    if (r.compass_bias_rad != 0) j["compass_bias_deg"] = rad_to_deg(r.compass_bias_rad);
    if (!r.event.empty()) j["event"] = r.event;
  }
  log << j.dump() << '\n';
}

// Puts OpenCV's thread count back as it was when a run ends, however it ends.
struct OpenCvThreads {
  int saved = cv::getNumThreads();
  ~OpenCvThreads() { cv::setNumThreads(saved); }
};

// Trial k's flight recorder (Options::record_dir), or none.
std::unique_ptr<FlightRecorder> start_flight(const Options& options, const Route& route, int k, std::uint64_t seed) {
  if (options.record_dir.empty()) return nullptr;
  FlightHeader header;
  header.kind = FlightKind::repeat;
  header.route_name = route.name;
  header.config = to_json(options.config);
  header.camera = route.camera;
  header.software_version = SEMVTR_VERSION;
  header.metadata = {{"world", options.repeat_world.name}, {"trial", k}, {"seed", seed}};
  return FlightStore(options.record_dir).start(header, &route);
}

DetectorTiming timing_of(const DetectorRecord& r) { return {r.latency_ms / 1000.0, 1.0 / r.rate_hz}; }

}  // namespace

DetectorRecord detector_record(const RealDetectorOptions& options, Detector& detector, const World& world) {
  DetectorRecord r;
  r.description = detector.describe();
  r.config = options.config;
  r.measured = options.latency_ms <= 0 && options.rate_hz <= 0;
  if (r.measured) {
    const auto m = measure_detector(detector, world);
    r.latency_ms = m.detect_ms;
    r.render_ms = m.render_ms;
  } else {
    r.latency_ms = options.latency_ms > 0 ? options.latency_ms : 1000.0 / options.rate_hz;
  }
  r.rate_hz = options.rate_hz > 0 ? options.rate_hz : 1000.0 / std::max(1e-3, r.latency_ms);
  if (1000.0 / r.rate_hz < r.latency_ms - 1e-9) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "a detector rate of %g frames/s is faster than a latency of %g ms allows with one "
                  "frame in flight (at most %g): lower --detector-rate-hz",
                  r.rate_hz, r.latency_ms, 1000.0 / r.latency_ms);
    throw std::invalid_argument(text);
  }
  return r;
}

namespace {

// The teach flight in `sim`: `next(sim)` once per step gives what reaches the recorder then, if
// anything, and `observe(t, it, vehicle)` takes it. The autopilot's commands depend on the pose
// only, never on what is seen.
template <class Next, class Observe>
void fly_teach(Simulator& sim, double dt, TeachResult& out, Next&& next, Observe&& observe) {
  TeachAutopilot pilot(sim.world());
  sim.reset(pilot.start_pose(), FlyingState::hovering);
  const double limit = 3.0 * pilot.duration_s() + 10.0;
  while (!pilot.finished() && sim.time_s() < limit && !sim.failure()) {
    if (auto seen = next(sim)) observe(sim.time_s(), *seen, own_state(sim, true));
    out.path.push_back(sim.pose());
    sim.step(pilot.command(sim.pose()), dt);
  }
  if (sim.failure()) throw std::runtime_error("the teach flight failed: " + *sim.failure());
  out.path_length_m = pilot.path().length_m();
  out.duration_s = sim.time_s();
}

}  // namespace

TeachResult teach(const World& world, const Config& config, std::uint64_t seed, const DetectorInLoop* real) {
  Simulator sim(world, seed);
  TeachRecorder recorder(world.name, sim.camera(), config);
  DetectorFeed feed(world, real);
  TeachResult out;
  fly_teach(
      sim, feed.step_s(), out, [&](Simulator& s) { return feed.next(s); },
      [&](double t, const std::vector<Detection>& seen, const VehicleState& v) { recorder.observe(t, seen, v); });
  out.route = recorder.take_route();
  out.detector_frames = feed.frames();
  out.detections = feed.detections();
  return out;
}

TeachResult teach(const World& world, const Config& config, std::uint64_t seed, const DetectorInLoop& real,
                  const std::vector<Detector*>& more) {
  if (more.empty()) return teach(world, config, seed, &real);
  std::vector<Detector*> readers{&real.detector};
  readers.insert(readers.end(), more.begin(), more.end());
  struct Seen {
    double t;
    std::size_t frame;
    VehicleState vehicle;
  };
  std::vector<Seen> seen;
  std::vector<std::vector<Detection>> frames;
  Simulator sim(world, seed);
  TeachResult out;
  {
    FramePool pool(readers, 2 * readers.size());
    pool.start();
    FrameTimeline<std::size_t> timeline(world, &real.timing);
    fly_teach(
        sim, timeline.step_s(), out,
        [&](Simulator& s) { return timeline.next([&] { return pool.submit(s.render()); }); },
        [&](double t, std::size_t frame, const VehicleState& v) {
          seen.push_back({t, frame, v});
        });
    frames = pool.results();
  }
  TeachRecorder recorder(world.name, sim.camera(), config);
  for (const auto& s : seen) recorder.observe(s.t, frames[s.frame], s.vehicle);
  out.route = recorder.take_route();
  out.detector_frames = static_cast<int>(frames.size());
  for (const auto& f : frames) out.detections += static_cast<long>(f.size());
  return out;
}

TrialResult run_trial(const World& world, const Route& route, const Config& config, std::uint64_t seed,
                      std::ostream* log, const DetectorInLoop* real, FlightRecorder* flight,
                      ExperienceRecorder* experience) {
  TrialResult out;
  out.seed = seed;
  std::mt19937_64 start_rng(mix_seed(seed));
  out.start = sample_repeat_start(world, start_rng);
  Simulator sim(world, mix_seed(seed + 1));
  sim.reset(out.start, FlyingState::hovering);
  TeachPath path(world.teach);
  PathProgress progress(path);
  Mission mission(config);
  mission.start_repeat(std::make_shared<const Route>(route));

  DetectorFeed feed(world, real);
  const double dt = feed.step_s();
  Mission::Step step;  // held between results (hover before the first), as the product does
  const double teach_duration = path.length_m() / std::max(1e-6, world.teach.speed_mps);
  const double limit = world.repeat.time_limit_factor * teach_duration;
  const Point2 end = world.teach.path.back();
  while (true) {
    const double t = sim.time_s();
    const auto detections = feed.next(sim);
    if (detections) {
      const VehicleState vehicle = own_state(sim, false);
      step = mission.observe(t, *detections, vehicle);
      if (flight) flight->tick(t, *detections, vehicle, step);
      if (flight) flight->heatmap_of(mission, step, kHeatmapRows);
      if (experience && step.repeat) experience->observe(t, *step.repeat, vehicle.heading_rad);
    }
    out.path.push_back(sim.pose());
    progress.update(sim.pose());
    if (detections && log) log_tick(*log, t, sim.pose(), sim.telemetry().yaw_rad, step);
    if (detections && step.repeat && step.repeat->event == "localized" && out.relocalized_after_s < 0)
      out.relocalized_after_s = t;
    if (mission.state() == MissionState::finished || mission.state() == MissionState::aborted) {
      const double err = std::hypot(sim.pose().x - end.x, sim.pose().y - end.y);
      out.endpoint_error_m = err;
      out.completion_time_s = t;
      if (mission.state() == MissionState::aborted)
        out.outcome = "timeout", out.detail = mission.reason();
      else if (err > world.repeat.success_radius_m)
        out.outcome = "wrong_end";
      else if (!progress.at_end())
        out.outcome = "wrong_end", out.detail = "finished on an earlier pass by the end";
      else
        out.outcome = "success";
      break;
    }
    if (t >= limit) {
      out.outcome = "timeout";
      out.detail = "time limit";
      break;
    }
    sim.step(step.command, dt);
    if (sim.failure()) {
      out.detail = *sim.failure();
      out.outcome = out.detail.find("left the arena") != std::string::npos ? "left_arena" : "collision";
      break;
    }
  }
  if (out.outcome != "success" && out.outcome != "wrong_end") {
    out.completion_time_s = sim.time_s();
    out.endpoint_error_m = std::hypot(sim.pose().x - end.x, sim.pose().y - end.y);
  }
  out.route_fraction = progress.fraction();
  out.detector_frames = feed.frames();
  out.detections = feed.detections();
  if (flight) flight->finish(out.outcome, out.detail);
  return out;
}

Result run(const Options& options, const Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  Result result;
  const bool real = static_cast<bool>(options.detector.make);
  const OpenCvThreads restore;
  const int jobs = std::max(1, options.jobs);
  // One detector per worker (a Detector is not thread-safe): the first times the detector, all
  // read the teach's frames, then each its worker's trials.
  std::vector<std::unique_ptr<Detector>> detectors;
  std::vector<DetectorInLoop> loops;
  if (real) {
    for (int j = 0; j < jobs; ++j) detectors.push_back(options.detector.make());
    result.detector = detector_record(options.detector, *detectors.front(), options.repeat_world);
    for (const auto& d : detectors) loops.push_back({*d, timing_of(*result.detector)});
  }
  if (options.route) {
    result.teach.route = *options.route;
  } else if (real) {
    std::vector<Detector*> more;
    for (std::size_t j = 1; j < detectors.size(); ++j) more.push_back(detectors[j].get());
    result.teach = teach(options.teach_world, options.config, options.seed, loops.front(), more);
  } else {
    result.teach = teach(options.teach_world, options.config, options.seed);
  }
  if (result.teach.route.keyframes.empty())
    throw std::runtime_error("the teach in " + options.teach_world.name + " recorded no keyframe: the detector made " +
                             std::to_string(result.teach.detections) + " detections in " +
                             std::to_string(result.teach.detector_frames) + " frames" +
                             (real ? " (a real detector finds little in worlds without pictures)" : ""));
  result.trials.resize(static_cast<std::size_t>(options.trials));
  if (!options.out_dir.empty()) std::filesystem::create_directories(options.out_dir + "/trials");
  std::atomic<int> next{0}, done{0};
  std::mutex report;
  std::exception_ptr failure;  // the first, rethrown once every worker has stopped
  const auto trials = [&](const DetectorInLoop* detector) {
    for (int k = next++; k < options.trials; k = next++) {
      std::ofstream log;
      if (!options.out_dir.empty()) {
        char name[32];
        std::snprintf(name, sizeof name, "/trials/%03d.jsonl", k);
        log.open(options.out_dir + name);
      }
      const std::uint64_t seed = options.seed + 1000 + static_cast<std::uint64_t>(k);
      const auto flight = start_flight(options, result.teach.route, k, seed);
      std::optional<ExperienceRecorder> experience;
      if (options.record_experiences)
        experience.emplace(result.teach.route.size(), result.teach.route.experiences.size());
      TrialResult r =
          run_trial(options.repeat_world, result.teach.route, options.config, seed, log.is_open() ? &log : nullptr,
                    detector, flight.get(), experience ? &*experience : nullptr);
      if (experience) {
        const MatcherConfig& m = options.config.matcher;
        r.experience = experience->experience(result.teach.route, options.config.similarity, m.experience_align_radius,
                                              m.experience_align_shift);
        r.experience_wins = experience->wins();
      }
      if (flight) r.flight = flight->id();
      if (const auto error = flight ? flight->take_error() : std::nullopt) r.flight += " (incomplete: " + *error + ")";
      result.trials[static_cast<std::size_t>(k)] = std::move(r);
      const int d = ++done;
      std::lock_guard lock(report);
      if (progress) progress(result.trials[static_cast<std::size_t>(k)], d, options.trials);
    }
  };
  const auto worker = [&](int j) {
    try {
      // J workers each running a CNN on OpenCV's thread pool would share the cores J times
      // over: one thread each when there are several (set per thread: some backends keep it so).
      if (real && jobs > 1) cv::setNumThreads(1);
      trials(real ? &loops[static_cast<std::size_t>(j)] : nullptr);
    } catch (...) {
      std::lock_guard lock(report);
      if (!failure) failure = std::current_exception();
      next = options.trials;  // the other workers stop after their trial
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(worker, j);
  worker(0);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace semvtr::experiment
