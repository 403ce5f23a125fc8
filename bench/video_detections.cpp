// What the H.264 video of `semvtr fake-bebop` costs the detector: at poses along a world's teach
// path, SSD (or --model ...) on the raw render and on the same picture after the fake's encoder
// and the driver's decoder (a second of hovering: 30 frames, the last one decoded), and how many
// of the raw detections the decoded picture keeps (same class, IoU >= 0.5).
//
// usage: video_detections WORLD.json|NAME [POSES] (run in the source tree, where models/ is)

#include <cstdio>
#include <iostream>

#include "bebop/detail/h264_codec.hpp"
#include "detail/decode.hpp"
#include "kept_detections.hpp"
#include "semvtr/detector/detector.hpp"
#include "semvtr/drone/simulator.hpp"
#include "semvtr/drone/teach_path.hpp"
#include "semvtr/drone/world.hpp"

using namespace semvtr;

namespace {

constexpr int kFps = 30;  // FakeBebopOptions::video_fps

// The picture as the server decodes it after `kFps` encodings of it.
cv::Mat through_h264(const cv::Mat& picture) {
  bebop::detail::H264Encoder encoder(
      {.width = picture.cols & ~1, .height = picture.rows & ~1, .fps = kFps, .key_interval = kFps});
  bebop::detail::H264Decoder decoder;
  std::optional<cv::Mat> decoded;
  for (int i = 0; i < kFps; ++i) {
    const bebop::Bytes unit = encoder.encode(picture);
    if (auto d = decoder.decode(unit)) decoded = std::move(d);
  }
  return decoded ? *decoded : cv::Mat();
}

using bench::kept;

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: video_detections WORLD.json [POSES]\n";
    return 2;
  }
  const World world = world_named(argv[1]);
  const int poses = argc > 2 ? std::stoi(argv[2]) : 8;
  auto detector = make_detector(detector_defaults(DetectorKind::ssd_onnx));
  TeachAutopilot teach(world);
  Simulator sim(world, 1);
  int raw_total = 0, decoded_total = 0, kept_total = 0;
  std::printf("%s, %s\n   s_m  raw  decoded  kept\n", world.name.c_str(), detector->describe().c_str());
  for (int i = 0; i < poses; ++i) {
    const double s = teach.path().length_m() * i / std::max(1, poses - 1);
    sim.reset(teach.path().pose_at(s));
    const cv::Mat raw = sim.render();
    const auto on_raw = detector->detect(raw);
    const auto on_decoded = detector->detect(through_h264(raw));
    const int k = kept(on_raw, on_decoded);
    std::printf("%6.2f %4zu %8zu %5d\n", s, on_raw.size(), on_decoded.size(), k);
    raw_total += static_cast<int>(on_raw.size());
    decoded_total += static_cast<int>(on_decoded.size());
    kept_total += k;
  }
  std::printf("total  %4d %8d %5d\n", raw_total, decoded_total, kept_total);
  return 0;
}
