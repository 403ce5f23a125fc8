// The only translation unit that includes OpenCV DNN (a heavy header).

#include <chrono>
#include <filesystem>
#include <sstream>

#include <opencv2/dnn.hpp>

#include "detail/decode.hpp"
#include "detail/labels.hpp"
#include "detail/preprocess.hpp"
#include "detail/tile.hpp"
#include "semvtr/detector/detector.hpp"

namespace semvtr {
namespace {

void require_file(const std::string& path, const std::string& what, const std::string& remedy) {
  if (path.empty() || !std::filesystem::is_regular_file(path))
    throw DetectorError(what + " '" + path + "' not found: " + remedy);
}

// NanoDet's training normalisation (BGR): (pixel - mean) / std per channel.
const cv::Scalar kNanoDetMean(103.53, 116.28, 123.675);
constexpr double kNanoDetStd[3] = {57.375, 57.12, 58.395};
constexpr int kNanoDetStrides[3] = {8, 16, 32};

bool is_onnx(const DetectorConfig& c) { return c.kind != DetectorKind::yolo_darknet; }

void require_model_files(const DetectorConfig& c) {
  if (is_onnx(c)) {
    require_file(c.model_path, "detector model",
                 "run `bash scripts/setup-models.sh` to fetch "
                 "and convert it, or give its path (detector.model_path, --model)");
    return;
  }
  const std::string remedy =
      "YOLO weights are not shipped; bring a Darknet .cfg and .weights "
      "and set detector.config_path and detector.model_path";
  require_file(c.config_path, "Darknet config", remedy);
  require_file(c.model_path, "Darknet weights", remedy);
}

bool use_cuda(const DetectorConfig& c) {
  return c.cuda && !cv::dnn::getAvailableTargets(cv::dnn::DNN_BACKEND_CUDA).empty();
}

cv::dnn::Net load_net(const DetectorConfig& c) {
  try {
    cv::dnn::Net net =
        is_onnx(c) ? cv::dnn::readNetFromONNX(c.model_path) : cv::dnn::readNetFromDarknet(c.config_path, c.model_path);
    if (net.empty()) throw DetectorError("the network in '" + c.model_path + "' is empty");
    const bool cuda = use_cuda(c);
    net.setPreferableBackend(cuda ? cv::dnn::DNN_BACKEND_CUDA : cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cuda ? cv::dnn::DNN_TARGET_CUDA : cv::dnn::DNN_TARGET_CPU);
    return net;
  } catch (const cv::Exception& e) {
    throw DetectorError("cannot load the network '" + c.model_path + "': " + e.what());
  }
}

int ceil_div(int a, int b) { return (a + b - 1) / b; }

// Milliseconds since `start`, which then moves to now.
double lap_ms(std::chrono::steady_clock::time_point& start) {
  const auto now = std::chrono::steady_clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - start).count();
  start = now;
  return ms;
}

// All kinds: load, resize the whole frame to the input (no letterbox), run, decode, finish.
class OpenCvDetector : public Detector {
 public:
  explicit OpenCvDetector(const DetectorConfig& config)
      : config_(config),
        labels_(detail::load_label_map(config.labels_path)),
        net_(load_net(config)),
        outputs_(output_names()) {
    if (config.kind == DetectorKind::ssd_onnx) anchors_ = detail::ssd_anchors(config.input_width, config.input_height);
  }

  std::vector<Detection> detect(const cv::Mat& bgr) override {
    if (bgr.empty() || bgr.type() != CV_8UC3)
      throw std::invalid_argument("detect: expected a non-empty 8-bit 3-channel BGR image");
    times_ = {};
    auto start = std::chrono::steady_clock::now();
    const cv::Mat frame = detail::preprocess(bgr, config_);
    times_.preprocess_ms = lap_ms(start);
    auto found = read(frame);
    if (config_.tile_px == 0) return found;
    for (const auto& r :
         detail::tile_row(frame.cols, frame.rows, config_.tile_px, config_.tile_count, config_.tile_center_y)) {
      const auto in_tile = read(frame(cv::Rect(r.x, r.y, r.width, r.height)));
      found =
          detail::merge_tile(std::move(found), in_tile, r, bgr.cols, bgr.rows, config_.nms_iou, config_.max_detections);
    }
    return found;
  }

  StageTimes last_stage_times() const override { return times_; }

  std::string describe() const override {
    std::ostringstream s;
    s << kind_name(config_.kind) << " " << config_.model_path << " " << config_.input_width << "x"
      << config_.input_height << " " << (use_cuda(config_) ? "cuda" : "cpu");
    if (config_.tile_px) s << " + " << config_.tile_count << " tile(s) of " << config_.tile_px << " px";
    if (detail::preprocesses(config_)) s << " + corrections " << detail::describe_preprocess(config_);
    return s.str();
  }

 private:
  // One forward pass on `bgr` (a frame or a tile of one); its stage times add to times_.
  std::vector<Detection> read(const cv::Mat& bgr) {
    auto start = std::chrono::steady_clock::now();
    net_.setInput(blob(bgr));
    times_.prepare_ms += lap_ms(start);
    std::vector<cv::Mat> out;
    try {
      net_.forward(out, outputs_);
    } catch (const cv::Exception& e) {
      throw DetectorError(std::string("the network failed on this frame: ") + e.what());
    }
    times_.network_ms += lap_ms(start);
    auto found = detail::finish(
        decode(out), {&labels_, config_.ignore_classes, bgr.cols, bgr.rows, config_.nms_iou, config_.max_detections});
    times_.decode_ms += lap_ms(start);
    return found;
  }

  std::vector<std::string> output_names() const {
    if (config_.kind == DetectorKind::ssd_onnx) return {"boxes", "scores"};
    return net_.getUnconnectedOutLayersNames();
  }

  cv::Mat blob(const cv::Mat& bgr) const {
    const cv::Size size(config_.input_width, config_.input_height);
    if (config_.kind == DetectorKind::ssd_onnx)  // RGB scaled to [-1, 1]
      return cv::dnn::blobFromImage(bgr, 1.0 / 127.5, size, cv::Scalar::all(127.5), true, false);
    if (config_.kind == DetectorKind::nanodet_onnx) {  // BGR, (pixel - mean) / std
      cv::Mat blob = cv::dnn::blobFromImage(bgr, 1.0, size, kNanoDetMean, false, false);
      for (int c = 0; c < 3; ++c) {
        cv::Mat plane(size, CV_32F, blob.ptr<float>(0, c));
        plane *= 1.0 / kNanoDetStd[c];
      }
      return blob;
    }
    return cv::dnn::blobFromImage(bgr, 1.0 / 255, size, cv::Scalar(), true, false);  // RGB 0..1
  }

  std::vector<detail::Candidate> decode(const std::vector<cv::Mat>& out) const {
    switch (config_.kind) {
      case DetectorKind::ssd_onnx:
        return decode_ssd(out);
      case DetectorKind::nanodet_onnx:
        return decode_nanodet(out);
      case DetectorKind::yolo_darknet:
        break;
    }
    return decode_yolo(out);
  }

  std::vector<detail::Candidate> decode_ssd(const std::vector<cv::Mat>& out) const {
    const cv::Mat& boxes = out.at(0);
    const cv::Mat& scores = out.at(1);
    const int n = static_cast<int>(anchors_.size());
    if (boxes.total() != std::size_t(n) * 4 || scores.dims != 3 || scores.size[1] != n)
      throw DetectorError("the SSD outputs do not match " + std::to_string(n) + " anchors of a " +
                          std::to_string(config_.input_width) + "x" + std::to_string(config_.input_height) + " input");
    return detail::decode_ssd(boxes.ptr<float>(), scores.ptr<float>(), anchors_, scores.size[2],
                              config_.confidence_threshold);
  }

  // NanoDet outputs, per stride, [1, cells, classes] scores and [1, cells, 4 * bins]
  // distributions; they are told apart by shape (the converted graph's names are TF's).
  std::vector<detail::Candidate> decode_nanodet(const std::vector<cv::Mat>& out) const {
    const int classes = static_cast<int>(labels_.size());
    std::vector<detail::Candidate> all;
    for (const int stride : kNanoDetStrides) {
      const int columns = ceil_div(config_.input_width, stride);
      const int rows = ceil_div(config_.input_height, stride);
      const cv::Mat* scores = nanodet_output(out, columns * rows, true);
      const cv::Mat* dists = nanodet_output(out, columns * rows, false);
      if (!scores || !dists || scores->size[2] != classes || dists->size[2] % 4)
        throw DetectorError("the NanoDet outputs have no " + std::to_string(classes) + "-class level of " +
                            std::to_string(columns) + "x" + std::to_string(rows) + " cells (stride " +
                            std::to_string(stride) + ") for a " + std::to_string(config_.input_width) + "x" +
                            std::to_string(config_.input_height) + " input");
      const detail::GflLevel level{scores->ptr<float>(), dists->ptr<float>(), columns, rows, stride};
      const auto c = detail::decode_gfl(level, classes, dists->size[2] / 4, config_.input_width, config_.input_height,
                                        config_.confidence_threshold);
      all.insert(all.end(), c.begin(), c.end());
    }
    return all;
  }

  // The [1, cells, n] output that has n == the label count (`scores`) or not.
  const cv::Mat* nanodet_output(const std::vector<cv::Mat>& out, int cells, bool scores) const {
    for (const cv::Mat& m : out)
      if (m.dims == 3 && m.size[1] == cells && (m.size[2] == static_cast<int>(labels_.size())) == scores) return &m;
    return nullptr;
  }

  std::vector<detail::Candidate> decode_yolo(const std::vector<cv::Mat>& out) const {
    std::vector<detail::Candidate> all;
    for (const cv::Mat& rows : out) {
      const auto c = detail::decode_yolo_rows(rows.ptr<float>(), rows.rows, rows.cols, config_.confidence_threshold);
      all.insert(all.end(), c.begin(), c.end());
    }
    return all;
  }

  DetectorConfig config_;
  std::vector<int> labels_;
  cv::dnn::Net net_;
  std::vector<std::string> outputs_;
  std::vector<detail::Anchor> anchors_;
  StageTimes times_;
};

}  // namespace

std::unique_ptr<Detector> make_detector(const DetectorConfig& config) {
  require_model_files(config);
  return std::make_unique<OpenCvDetector>(config);
}

}  // namespace semvtr
