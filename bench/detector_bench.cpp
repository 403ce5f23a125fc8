// Detector speed: frames per second and per-frame latency of each model and input size on a
// real 768x576 photo, the whole detect() call (resize, network, decoding, NMS), with the mean
// wall time of each stage (prepare_ms, network_ms, decode_ms).
// SSD MobileNet V2 (its lean and float graphs side by side) and NanoDet need
// `bash scripts/setup-models.sh`; SEMVTR_MODELS_DIR=DIR reads them from DIR instead of models/.
// The YOLO network is YOLOv3-tiny shaped with random weights (speed does not depend on them).

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "detail/preprocess.hpp"
#include "detail/tile.hpp"
#include "semvtr/detector/detector.hpp"

namespace {

using namespace semvtr;

const std::string kSource = SEMVTR_SOURCE_DIR;

// A model file of setup-models.sh given as "models/NAME", in SEMVTR_MODELS_DIR if set.
std::string model_file(const std::string& path) {
  const char* dir = std::getenv("SEMVTR_MODELS_DIR");
  if (!dir) return kSource + "/" + path;
  return (std::filesystem::path(dir) / std::filesystem::path(path).filename()).string();
}
const std::filesystem::path kWork = std::filesystem::temp_directory_path() / "semvtr-detector-bench";

cv::Mat photo() {
  static const cv::Mat m = cv::imread("/usr/share/darknet/data/dog.jpg");
  return m;
}

// A Darknet network written layer by layer: the .cfg text and each conv layer's shape.
struct DarknetNet {
  std::ostringstream cfg;
  std::vector<std::array<int, 4>> convs;  // filters, inputs, kernel, batch_normalize
  std::vector<int> channels;              // output channels of each layer, for routes

  void conv(int filters, int kernel, int stride = 1, bool linear = false) {
    const int in = channels.empty() ? 3 : channels.back();
    cfg << "[convolutional]\n"
        << (linear ? "" : "batch_normalize=1\n") << "filters=" << filters << "\nsize=" << kernel
        << "\nstride=" << stride << "\npad=1\nactivation=" << (linear ? "linear" : "leaky") << "\n\n";
    convs.push_back({filters, in, kernel, linear ? 0 : 1});
    channels.push_back(filters);
  }
  void maxpool(int stride) {
    cfg << "[maxpool]\nsize=2\nstride=" << stride << "\n\n";
    channels.push_back(channels.back());
  }
  void yolo(const char* mask) {
    cfg << "[yolo]\nmask=" << mask << "\nanchors=10,14, 23,27, 37,58, 81,82, 135,169, 344,319\n"
        << "classes=80\nnum=6\n\n";
    channels.push_back(channels.back());
  }
  void route(const std::vector<int>& layers) {  // absolute layer indices
    cfg << "[route]\nlayers=";
    int c = 0;
    for (std::size_t i = 0; i < layers.size(); ++i) {
      cfg << (i ? "," : "") << layers[i];
      c += channels[static_cast<std::size_t>(layers[i])];
    }
    cfg << "\n\n";
    channels.push_back(c);
  }
  void upsample() {
    cfg << "[upsample]\nstride=2\n\n";
    channels.push_back(channels.back());
  }

  // Writes NAME.cfg and NAME.weights (random) and returns a config that loads them.
  DetectorConfig write(const std::string& name, int size) {
    std::filesystem::create_directories(kWork);
    const auto base = kWork / name;
    std::ofstream(base.string() + ".cfg") << "[net]\nwidth=" << size << "\nheight=" << size << "\nchannels=3\n\n"
                                          << cfg.str();
    std::ofstream w(base.string() + ".weights", std::ios::binary);
    const std::int32_t version[3] = {0, 2, 0};
    const std::uint64_t seen = 0;
    w.write(reinterpret_cast<const char*>(version), sizeof version);
    w.write(reinterpret_cast<const char*>(&seen), sizeof seen);
    std::mt19937 rng(1);
    std::normal_distribution<float> normal(0.0f, 0.05f);
    for (const auto& [filters, in, kernel, bn] : convs) {
      // Biases (and batch-norm scales, means, variances): ones keep the variances positive.
      std::vector<float> v(static_cast<std::size_t>(filters) * (bn ? 4 : 1), 1.0f);
      std::vector<float> weights(static_cast<std::size_t>(filters * in * kernel * kernel));
      for (auto& x : weights) x = normal(rng);
      w.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * 4));
      w.write(reinterpret_cast<const char*>(weights.data()), std::streamsize(weights.size() * 4));
    }
    DetectorConfig c;
    c.kind = DetectorKind::yolo_darknet;
    c.config_path = base.string() + ".cfg";
    c.model_path = base.string() + ".weights";
    c.labels_path = "/usr/share/darknet/data/coco.names";
    c.input_width = c.input_height = size;
    return c;
  }
};

DetectorConfig yolov3_tiny(int size) {
  DarknetNet n;
  for (int f : {16, 32, 64, 128, 256}) {
    n.conv(f, 3);
    n.maxpool(2);
  }
  n.conv(512, 3);  // 10
  n.maxpool(1);
  n.conv(1024, 3);
  n.conv(256, 1);  // 13
  n.conv(512, 3);
  n.conv(255, 1, 1, true);
  n.yolo("3,4,5");  // 16
  n.route({13});
  n.conv(128, 1);
  n.upsample();
  n.route({19, 8});
  n.conv(256, 3);
  n.conv(255, 1, 1, true);
  n.yolo("0,1,2");
  return n.write("yolov3-tiny-" + std::to_string(size), size);
}

// OpenCV threads: 1 shows the cost of a frame, 2 what this 2-core machine delivers.
void run(benchmark::State& state, const DetectorConfig& config, int threads) {
  cv::setNumThreads(threads);
  const cv::Mat frame = photo();
  if (frame.empty()) return state.SkipWithError("/usr/share/darknet/data/dog.jpg is missing");
  std::unique_ptr<Detector> detector;
  try {
    detector = make_detector(config);
  } catch (const DetectorError& e) {
    return state.SkipWithError(e.what());
  }
  detector->detect(frame);  // warm-up: the first run allocates
  StageTimes sum;
  for (auto _ : state) {
    benchmark::DoNotOptimize(detector->detect(frame));
    const StageTimes t = detector->last_stage_times();
    sum.prepare_ms += t.prepare_ms;
    sum.network_ms += t.network_ms;
    sum.decode_ms += t.decode_ms;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["prepare_ms"] = sum.prepare_ms / n;
  state.counters["network_ms"] = sum.network_ms / n;
  state.counters["decode_ms"] = sum.decode_ms / n;
  state.SetItemsProcessed(state.iterations());  // items/s = frames/s
  state.SetLabel(detector->describe() + ", " + std::to_string(threads) + " thread(s)");
}

// The same network as two graphs: 0 the lean one (the default), 1 the plain float one.
void BM_SsdMobileNetV2(benchmark::State& state) {
  DetectorConfig c;
  c.model_path = model_file(state.range(0) == 0 ? kSsdLeanModel : kSsdFloatModel);
  c.labels_path = model_file(c.labels_path);
  run(state, c, static_cast<int>(state.range(1)));
}
BENCHMARK(BM_SsdMobileNetV2)
    ->ArgNames({"float", "threads"})
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// The whole frame and photo-arena's two tiles of 300 px (`--tile 300 --tiles 2`) through the
// default SSD graph on one thread: three forward passes, as detect() runs them (batch 0), or one
// pass of a batch of three 300x300 images (batch 1). The network's work only (blobs and forward
// passes; decoding is the same either way), on dog.jpg as an 856x480 camera frame.
void BM_SsdTiles(benchmark::State& state) {
  cv::setNumThreads(1);
  if (photo().empty()) return state.SkipWithError("/usr/share/darknet/data/dog.jpg is missing");
  cv::Mat frame;
  cv::resize(photo(), frame, cv::Size(856, 480), 0, 0, cv::INTER_AREA);
  std::vector<cv::Mat> images{frame};
  for (const auto& r : detail::tile_row(frame.cols, frame.rows, 300, 2, 0.5f))
    images.push_back(frame(cv::Rect(r.x, r.y, r.width, r.height)));
  const std::string model = model_file(kSsdLeanModel);
  if (!std::filesystem::exists(model))
    return state.SkipWithError((model + " is missing: bash scripts/setup-models.sh").c_str());
  cv::dnn::Net net = cv::dnn::readNetFromONNX(model);
  const std::vector<std::string> outputs{"boxes", "scores"};
  const cv::Size input(300, 300);
  const double scale = 1.0 / 127.5;  // RGB to [-1, 1], as detect() prepares it
  const cv::Scalar mean = cv::Scalar::all(127.5);
  const auto passes = [&] {
    std::vector<cv::Mat> out;
    try {
      if (state.range(0)) {
        net.setInput(cv::dnn::blobFromImages(images, scale, input, mean, true, false));
        net.forward(out, outputs);
      } else {
        for (const cv::Mat& image : images) {
          net.setInput(cv::dnn::blobFromImage(image, scale, input, mean, true, false));
          net.forward(out, outputs);
        }
      }
    } catch (const cv::Exception& e) {
      const std::string why =
          std::string("the graph cannot read a batch of 3 (an old file? bash scripts/setup-models.sh): ") + e.what();
      state.SkipWithError(why.c_str());
      return false;
    }
    return true;
  };
  if (!passes()) return;  // warm-up: the first run allocates
  for (auto _ : state) passes();
  state.SetItemsProcessed(state.iterations());  // items/s = frames/s, each with its 2 tiles
  state.SetLabel(state.range(0) ? "one pass of a batch of 3" : "3 passes");
}
BENCHMARK(BM_SsdTiles)
    ->ArgName("batch")
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// NanoDet's converted graph runs at any multiple of 32 (its resizes are by scale factors).
void BM_NanoDet(benchmark::State& state) {
  DetectorConfig c = detector_defaults(DetectorKind::nanodet_onnx);
  c.model_path = model_file(c.model_path);
  c.input_width = c.input_height = static_cast<int>(state.range(0));
  run(state, c, static_cast<int>(state.range(1)));
}
BENCHMARK(BM_NanoDet)
    ->ArgNames({"size", "threads"})
    ->ArgsProduct({{320, 416}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

void BM_YoloV3Tiny(benchmark::State& state) {
  run(state, yolov3_tiny(static_cast<int>(state.range(0))), static_cast<int>(state.range(1)));
}
BENCHMARK(BM_YoloV3Tiny)
    ->ArgNames({"size", "threads"})
    ->ArgsProduct({{224, 320, 416}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// The corrections before the network (detail/preprocess.hpp) alone, on dog.jpg as an 856x480
// camera frame (the Bebop's), clean (0) or under photo-arena-dim's light (1: exposure 0.45, a
// warm tint, noise of 6 levels); one thread. Corrections: 0 gray world + level 110, 1 Gaussian
// sigma 1, 2 median 3x3, 3 bilateral 2 px / 40, 4 all of photo-arena-dim's (gray world, level
// 110, bilateral 2 px / 40 from noise 5: on a clean frame the noise estimate skips the filter).
void BM_Corrections(benchmark::State& state) {
  cv::setNumThreads(1);
  if (photo().empty()) return state.SkipWithError("/usr/share/darknet/data/dog.jpg is missing");
  cv::Mat frame;
  cv::resize(photo(), frame, cv::Size(856, 480), 0, 0, cv::INTER_AREA);
  if (state.range(1)) {
    cv::Mat f, noise(frame.size(), CV_32FC3);
    frame.convertTo(f, CV_32FC3);
    cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(6));
    cv::Mat(f.mul(cv::Scalar(0.45 * 0.75, 0.45 * 0.95, 0.45 * 1.1)) + noise).convertTo(frame, CV_8UC3);
  }
  DetectorConfig c;
  const auto which = state.range(0);
  if (which == 0 || which == 4) {
    c.white_balance = WhiteBalance::gray_world;
    c.target_mean = 110;
  }
  if (which == 1) c.denoise = Denoise::gaussian;
  if (which == 2) c.denoise = Denoise::median;
  if (which >= 3) {
    c.denoise = Denoise::bilateral;
    c.denoise_px = 2;
    c.denoise_level = 40;
  }
  if (which == 4) c.denoise_min_noise = 5;
  for (auto _ : state) benchmark::DoNotOptimize(detail::preprocess(frame, c));
  state.SetLabel(detail::describe_preprocess(c) + (state.range(1) ? ", dim frame" : ", clean frame"));
}
BENCHMARK(BM_Corrections)
    ->ArgNames({"correction", "dim"})
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

}  // namespace

BENCHMARK_MAIN();
