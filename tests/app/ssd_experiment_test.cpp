// The real SSD in the experiment loop (models/ from scripts/setup-models.sh): timed on rendered
// frames of the world, and reading them at its rate. Slow (a CNN per frame): label `slow`.

#include <catch2/catch.hpp>

#include <algorithm>

#include "experiment/experiment.hpp"

using namespace semvtr;

namespace {

DetectorConfig ssd() {
  DetectorConfig c;
  c.model_path = SEMVTR_SOURCE_DIR "/models/ssd_mobilenet_v2_coco.onnx";
  c.labels_path = SEMVTR_SOURCE_DIR "/models/coco_labels.txt";
  return c;
}

World short_arena() {  // the SFU arena's first leg, 4 m, about 18 s
  World w = default_world();
  w.teach.path.resize(2);
  return w;
}

}  // namespace

TEST_CASE("the SSD is timed on the world's frames and reads a teach's frames at the rate set", "[slow][ssd]") {
  const auto detector = make_detector(ssd());
  experiment::RealDetectorOptions o;
  o.config = ssd();
  const auto measured = experiment::detector_record(o, *detector, short_arena());
  CHECK(measured.measured);
  CHECK(measured.description.find("ssd_onnx") != std::string::npos);
  CHECK(measured.latency_ms > 1);  // a CNN takes milliseconds a frame, not microseconds
  CHECK(measured.rate_hz * measured.latency_ms == Approx(1000));
  CHECK(measured.render_ms > 0);

  // A period the measured latency fits in, also on a loaded machine (a period below it is refused).
  const double period_s = std::max(0.25, 2 * measured.latency_ms / 1000);
  const experiment::DetectorInLoop real{*detector, {measured.latency_ms / 1000, period_s}};
  const auto taught = experiment::teach(short_arena(), Config{}, 1, &real);
  CHECK(static_cast<double>(taught.detector_frames) == Approx(taught.duration_s / period_s).margin(1));
}
