// A real detector in the experiment loop (experiment/detector_feed.hpp, experiment.hpp), with a
// fake Detector that counts its calls: frames rendered and read on the detector's schedule, the
// mission observed only when a result arrives, one detector per worker, and the records.

#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "experiment/detector_feed.hpp"
#include "experiment/experiment.hpp"
#include "experiment/frame_pool.hpp"
#include "experiment/worlds.hpp"
#include "semvtr/drone/teach_path.hpp"

using namespace semvtr;

namespace {

// One detection per frame whose top edge is the frame's number (0, 1, 2, ...), so a result
// tells which frame it came from.
class FrameCounter : public Detector {
 public:
  std::vector<Detection> detect(const cv::Mat& bgr) override {
    CHECK(bgr.type() == CV_8UC3);  // a rendered picture
    Detection d;
    d.class_id = 62, d.class_name = "chair", d.confidence = 0.9f;
    d.box = {400, static_cast<float>(calls), 480, static_cast<float>(calls) + 80};
    ++calls;
    return {d};
  }
  std::string describe() const override { return "frame counter"; }
  int calls = 0;
};

// Detections that depend on the picture only (its mean colour), not on the order of the calls:
// one or two chairs placed by the mean's blue and green.
class PictureDigest : public Detector {
 public:
  std::vector<Detection> detect(const cv::Mat& bgr) override {
    const cv::Scalar m = cv::mean(bgr);
    Detection d;
    d.class_id = 62, d.class_name = "chair", d.confidence = 0.9f;
    d.box = {static_cast<float>(3 * m[0]), static_cast<float>(2 * m[1]), static_cast<float>(3 * m[0] + 60),
             static_cast<float>(2 * m[1] + 80)};
    std::vector<Detection> out{d};
    if (static_cast<int>(m[2] * 10) % 2) d.box.x1 += 200, d.box.x2 += 200, out.push_back(d);
    ++calls;
    return out;
  }
  std::string describe() const override { return "picture digest"; }
  std::atomic<int> calls{0};
};

// Fails on its third picture.
class FailsOnThird : public Detector {
 public:
  std::vector<Detection> detect(const cv::Mat&) override {
    if (++calls == 3) throw DetectorError("the network failed on a frame");
    return {};
  }
  std::string describe() const override { return "fails on the third"; }
  std::atomic<int> calls{0};
};

// Hovers 30 steps of `feed`, checking that each result reaches the mission `delay_s` after its
// frame was captured; returns how many results arrived.
int hover_30_steps(Simulator& sim, experiment::DetectorFeed& feed, const FrameCounter& fake, double delay_s) {
  std::vector<double> captured_s;  // sim time of frame n
  int results = 0;
  for (int k = 0; k < 30; ++k) {
    const int before = fake.calls;
    const auto detections = feed.next(sim);
    if (fake.calls > before) captured_s.push_back(sim.time_s());
    if (detections) {
      REQUIRE(detections->size() == 1);
      const auto frame = static_cast<std::size_t>(detections->front().box.y1);
      INFO("frame " << frame << " observed at " << sim.time_s());
      CHECK(sim.time_s() - captured_s.at(frame) == Approx(delay_s).margin(1e-9));
      ++results;
    }
    sim.step(VelocityCommand::hover(), feed.step_s());
  }
  return results;
}

// The SFU arena with its teach path cut to the first leg (4 m north, about 18 s), and no camera
// latency: these cases time the detector's own.
World short_arena() {
  World w = default_world();
  w.teach.path.resize(2);
  w.camera.latency_ms = 0;
  return w;
}

// Teach and `trials` repeats there on 2 workers; a real detector at 50 ms and 5 frames/s whose
// loads `make` counts in `loaded`.
experiment::Options short_run(int trials, std::atomic<int>& loaded,
                              std::function<std::unique_ptr<Detector>(int)> make) {
  experiment::Options o;
  o.teach_world = o.repeat_world = short_arena();
  o.trials = trials;
  o.jobs = 2;
  o.detector.make = [&loaded, make] { return make(loaded++); };
  o.detector.latency_ms = 50;
  o.detector.rate_hz = 5;
  return o;
}

}  // namespace

TEST_CASE("with a real detector the mission reads each frame one latency after it was captured", "[real_detector]") {
  const World world = short_arena();
  Simulator sim(world, 1);
  sim.reset(TeachPath(world.teach).pose_at(0));
  FrameCounter fake;
  const experiment::DetectorInLoop real{fake, {0.050, 1.0 / 15}};
  experiment::DetectorFeed feed(world, &real);
  REQUIRE(feed.step_s() == Approx(1.0 / world.camera.fps));
  // 50 ms: at the first 30 Hz step after it, two steps after capture.
  const int results = hover_30_steps(sim, feed, fake, 2.0 / 30);
  CHECK(fake.calls == 15);  // every other step
  CHECK(results == 14);     // the last frame's result is still on its way
  CHECK(feed.frames() == 15);
  CHECK(feed.detections() == 15);
}

TEST_CASE("a teach and a trial with a real detector read frames at its rate and observe at results",
          "[real_detector]") {
  const World world = short_arena();
  FrameCounter fake;
  // 50 ms latency, 5 frames/s: frames at steps 0, 6, 12, ..., results at steps 2, 8, 14, ...
  const experiment::DetectorInLoop real{fake, {0.050, 0.2}};
  const auto taught = experiment::teach(world, Config{}, 1, &real);
  CHECK(taught.detector_frames == fake.calls);
  CHECK(static_cast<double>(taught.detector_frames) == Approx(taught.duration_s / 0.2).margin(1));
  CHECK(taught.detections == taught.detector_frames);
  REQUIRE_FALSE(taught.route.keyframes.empty());

  fake.calls = 0;
  std::ostringstream log;
  const auto trial = experiment::run_trial(world, taught.route, Config{}, 7, &log, &real);
  CHECK(trial.detector_frames == fake.calls);
  CHECK(static_cast<double>(trial.detector_frames) == Approx(trial.completion_time_s / 0.2).margin(1));
  std::istringstream lines(log.str());
  int observations = 0;
  for (std::string line; std::getline(lines, line); ++observations) {
    const double steps = nlohmann::json::parse(line)["t"].get<double>() * world.camera.fps;
    INFO("observed at step " << steps);
    CHECK(std::fmod(steps + 0.5, 6.0) == Approx(2.5).margin(1e-6));  // step 6 m + 2
  }
  CHECK((observations == trial.detector_frames || observations == trial.detector_frames - 1));
  // Poses every camera step, not every observation.
  CHECK(static_cast<double>(trial.path.size()) == Approx(trial.completion_time_s * world.camera.fps).margin(2));
}

TEST_CASE("a run loads one detector per worker and records it in results.json", "[real_detector]") {
  std::atomic<int> loaded{0};
  auto o = short_run(3, loaded, [](int) { return std::make_unique<FrameCounter>(); });
  o.detector.config.confidence_threshold = 0.35f;
  const auto result = experiment::run(o);
  CHECK(loaded == 2);  // this thread's (the teach and its trials) and the other worker's
  const auto j = experiment::to_json(result, o);
  const auto& d = j["detector"];
  CHECK(d["kind"] == "ssd_onnx");
  CHECK(d["description"] == "frame counter");
  CHECK(d["threshold"].get<double>() == Approx(0.35));
  CHECK(d["input_width"] == 300);
  CHECK(d["input_height"] == 300);
  CHECK(d["rate_hz"].get<double>() == 5);
  CHECK(d["latency_ms"].get<double>() == 50);
  CHECK(d["timing"] == "configured");
  CHECK(j["teach"]["detector_frames"].get<int>() == Approx(result.teach.duration_s * 5).margin(1));
  for (const auto& t : j["trials"]) {
    CHECK(t["detector_frames"].get<double>() == Approx(t["completion_time_s"].get<double>() * 5).margin(1));
    CHECK(t["detections"] == t["detector_frames"]);
  }
  const std::string md = experiment::report_markdown(result, o);
  CHECK(md.find("Detector: frame counter, threshold 0.35: 5.0 frames/s, latency 50.0 ms (configured)") !=
        std::string::npos);
}

TEST_CASE("an unconfigured detector is timed on frames of the world, one frame in flight", "[real_detector]") {
  FrameCounter fake;
  experiment::RealDetectorOptions o;
  const auto measured = experiment::detector_record(o, fake, short_arena());
  CHECK(measured.measured);
  CHECK(fake.calls == 22);  // 2 to warm up, 20 timed
  CHECK(measured.latency_ms >= 0);
  CHECK(measured.rate_hz * std::max(1e-3, measured.latency_ms) == Approx(1000));
  o.latency_ms = 50;  // the period follows the latency
  CHECK(experiment::detector_record(o, fake, short_arena()).rate_hz == Approx(20));
  o.latency_ms = 0, o.rate_hz = 10;  // the latency follows the period
  CHECK(experiment::detector_record(o, fake, short_arena()).latency_ms == Approx(100));
  o.latency_ms = 150;  // 10 frames/s cannot take 150 ms each with one in flight
  CHECK_THROWS_AS(experiment::detector_record(o, fake, short_arena()), std::invalid_argument);
}

TEST_CASE("without a real detector the experiment's figures are those from before it existed", "[real_detector]") {
  // sfu-arena, 3 trials, seed 1, computed before the real detector was added (commit f6f2eb6),
  // with the method of that time: the mechanisms added since off. Computed again when the
  // simulator's reported speed got its per-flight scale error (session 13); the camera latency,
  // the compass bias learning, the virtual lane's straight steps past the end and the lateral
  // estimate's floor placement, the end's size trend and the corners held to the translation
  // flown and the match's heading, added since, are off too.
  experiment::Options o;
  o.teach_world = o.repeat_world = load_world(SEMVTR_SHARED_DIR "/worlds/sfu-arena.json");
  o.teach_world.camera.latency_ms = o.repeat_world.camera.latency_ms = 0;
  o.config.controller.pair_turned = false;
  o.config.mission.end_scale_position_fraction = 0.0;
  o.config.mission.end_scale_window = 3;
  o.config.mission.end_reference_keyframes = 1;
  o.config.matcher.prior_odometry = false;
  o.config.mission.compass_bias.max_deg = 0.0;
  o.config.controller.lookahead_straight_past_end = false;
  o.config.controller.lateral_offset.floor_placement = false;
  o.config.mission.end_trend.enabled = false;
  o.config.matcher.turn_translation_gate_deg = 0.0;
  o.config.controller.compare_max_turn_from_match_deg = 0.0;
  o.trials = 3;
  o.jobs = 2;
  const auto result = experiment::run(o);
  CHECK(result.teach.route.size() == 265);
  CHECK(result.teach.duration_s == Approx(53.0).margin(1e-9));
  CHECK(result.teach.detector_frames == 795);  // 53 s at 15 Hz
  const double errors[] = {0.1590481514804303, 0.18196051448073478, 0.141429490889293};
  const double times[] = {34.4666666666667, 49.20000000000076, 46.133333333333944};
  REQUIRE(result.trials.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    INFO("trial " << i);
    CHECK(result.trials[i].outcome == "success");
    CHECK(result.trials[i].endpoint_error_m == Approx(errors[i]).margin(1e-12));
    CHECK(result.trials[i].completion_time_s == Approx(times[i]).margin(1e-9));
    CHECK(static_cast<double>(result.trials[i].detector_frames) == Approx(times[i] * 15).margin(1));
  }
  CHECK(experiment::to_json(result, o)["detector"]["kind"] == "world_model");
}

TEST_CASE("the worlds summary records the real detector and its frames", "[real_detector][worlds]") {
  experiment::WorldsOptions o;
  o.kinds = {WorldKind::room};
  o.count = 1;
  o.trials = 1;
  o.seed = 5;
  o.detector.make = [] { return std::make_unique<FrameCounter>(); };
  o.detector.latency_ms = 100;
  o.detector.rate_hz = 4;
  const auto result = experiment::run_worlds(o);
  REQUIRE(result.worlds.size() == 1);
  const auto j = experiment::summary_json(result, o);
  const auto& w = j["worlds"][0];
  CHECK(w["detector_rate_hz"].get<double>() == 4);
  CHECK(w["detector_latency_ms"].get<double>() == 100);
  CHECK(w["detections"] == w["detector_frames"]);  // one per frame
  CHECK(w["detector_frames"].get<int>() > 0);
  CHECK(j["detector"]["kind"] == "ssd_onnx");
  CHECK(j["detector"]["timing"] == "configured");
  CHECK(j["detector"]["frames"] == w["detector_frames"]);
  CHECK(j["detector"]["median_rate_hz"].get<double>() == 4);
  CHECK(experiment::summary_markdown(result, o).find("latency 100.0 ms, 4.0 frames/s (configured, medians)") !=
        std::string::npos);
}

TEST_CASE("a worker whose detector does not load fails the run with its message", "[real_detector]") {
  std::atomic<int> loaded{0};
  const auto o = short_run(2, loaded, [](int n) -> std::unique_ptr<Detector> {
    if (n == 0) return std::make_unique<FrameCounter>();
    throw DetectorError("detector model 'x.onnx' not found");
  });
  CHECK_THROWS_WITH(experiment::run(o), "detector model 'x.onnx' not found");
}

TEST_CASE("a camera latency comes on top of the detector's: the mission reads each frame that much later",
          "[real_detector]") {
  World world = short_arena();
  world.camera.latency_ms = 100;  // 3 steps of 30 Hz
  Simulator sim(world, 1);
  sim.reset(TeachPath(world.teach).pose_at(0));
  FrameCounter fake;
  const experiment::DetectorInLoop real{fake, {0.050, 1.0 / 15}};
  experiment::DetectorFeed feed(world, &real);
  // 50 ms of detector (2 steps) and 100 ms of camera (3 steps): 5 steps after capture.
  const int results = hover_30_steps(sim, feed, fake, 5.0 / 30);
  CHECK(fake.calls == 15);
  CHECK(results == 13);  // frames 13 and 14 are still on their way
}

TEST_CASE("a teach read by two detectors at once records the route one detector records", "[real_detector]") {
  World world = short_arena();
  world.camera.latency_ms = 100;
  PictureDigest one, two;
  const experiment::DetectorInLoop real{one, {0.050, 0.1}};
  const int threads = cv::getNumThreads();
  const auto serial = experiment::teach(world, Config{}, 1, &real);
  const auto shared = experiment::teach(world, Config{}, 1, real, {&two});
  REQUIRE(serial.route.keyframes.size() > 10);
  CHECK(shared.route == serial.route);
  CHECK(shared.path == serial.path);
  CHECK(shared.duration_s == serial.duration_s);
  CHECK(shared.detector_frames == serial.detector_frames);
  CHECK(shared.detections == serial.detections);
  CHECK(one.calls + two.calls == 2 * serial.detector_frames);  // each frame read once in each teach
  CHECK(cv::getNumThreads() == threads);                       // OpenCV's pool as it was
}

TEST_CASE("a frame pool hands the results back in the order the pictures came", "[real_detector]") {
  PictureDigest a, b;
  std::vector<cv::Mat> pictures;
  for (int k = 0; k < 12; ++k) pictures.emplace_back(20, 30, CV_8UC3, cv::Scalar(10 * k, 5 * k, k));
  experiment::FramePool pool({&a, &b}, 2);
  pool.start();
  for (std::size_t k = 0; k < pictures.size(); ++k) CHECK(pool.submit(pictures[k]) == k);
  const auto results = pool.results();
  REQUIRE(results.size() == pictures.size());
  PictureDigest alone;
  for (std::size_t k = 0; k < pictures.size(); ++k) CHECK(results[k] == alone.detect(pictures[k]));
}

TEST_CASE("a frame pool whose detector fails gives its error, not a partial teach", "[real_detector]") {
  FailsOnThird failing;
  experiment::FramePool pool({&failing}, 1);
  pool.start();
  for (int k = 0; k < 6; ++k) pool.submit(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(0)));
  CHECK_THROWS_WITH(pool.results(), "the network failed on a frame");
}
