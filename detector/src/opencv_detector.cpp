// The only translation unit that includes OpenCV DNN (a heavy header).

#include <filesystem>
#include <sstream>

#include <opencv2/dnn.hpp>

#include "detail/decode.hpp"
#include "detail/labels.hpp"
#include "semvtr/detector/detector.hpp"

namespace semvtr {
namespace {

void require_file(const std::string& path, const std::string& what, const std::string& remedy) {
  if (path.empty() || !std::filesystem::is_regular_file(path))
    throw DetectorError(what + " '" + path + "' not found: " + remedy);
}

void require_model_files(const DetectorConfig& c) {
  if (c.kind == DetectorKind::ssd_onnx) {
    require_file(c.model_path, "detector model", "run `bash scripts/setup-models.sh` to fetch "
                 "and convert it, or give its path (detector.model_path, --model)");
    return;
  }
  const std::string remedy = "YOLO weights are not shipped; bring a Darknet .cfg and .weights "
                             "and set detector.config_path and detector.model_path";
  require_file(c.config_path, "Darknet config", remedy);
  require_file(c.model_path, "Darknet weights", remedy);
}

bool use_cuda(const DetectorConfig& c) {
  return c.cuda && !cv::dnn::getAvailableTargets(cv::dnn::DNN_BACKEND_CUDA).empty();
}

cv::dnn::Net load_net(const DetectorConfig& c) {
  try {
    cv::dnn::Net net = c.kind == DetectorKind::ssd_onnx
                           ? cv::dnn::readNetFromONNX(c.model_path)
                           : cv::dnn::readNetFromDarknet(c.config_path, c.model_path);
    if (net.empty()) throw DetectorError("the network in '" + c.model_path + "' is empty");
    const bool cuda = use_cuda(c);
    net.setPreferableBackend(cuda ? cv::dnn::DNN_BACKEND_CUDA : cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cuda ? cv::dnn::DNN_TARGET_CUDA : cv::dnn::DNN_TARGET_CPU);
    return net;
  } catch (const cv::Exception& e) {
    throw DetectorError("cannot load the network '" + c.model_path + "': " + e.what());
  }
}

// Both kinds: load, resize the whole frame to the input (no letterbox), run, decode, finish.
class OpenCvDetector : public Detector {
 public:
  explicit OpenCvDetector(const DetectorConfig& config)
      : config_(config), labels_(detail::load_label_map(config.labels_path)),
        net_(load_net(config)), outputs_(output_names()) {
    if (config.kind == DetectorKind::ssd_onnx)
      anchors_ = detail::ssd_anchors(config.input_width, config.input_height);
  }

  std::vector<Detection> detect(const cv::Mat& bgr) override {
    if (bgr.empty() || bgr.type() != CV_8UC3)
      throw std::invalid_argument("detect: expected a non-empty 8-bit 3-channel BGR image");
    net_.setInput(blob(bgr));
    std::vector<cv::Mat> out;
    try {
      net_.forward(out, outputs_);
    } catch (const cv::Exception& e) {
      throw DetectorError(std::string("the network failed on this frame: ") + e.what());
    }
    const auto candidates = config_.kind == DetectorKind::ssd_onnx ? decode_ssd(out)
                                                                   : decode_yolo(out);
    return detail::finish(candidates, {&labels_, config_.ignore_classes, bgr.cols, bgr.rows,
                                       config_.nms_iou, config_.max_detections});
  }

  std::string describe() const override {
    std::ostringstream s;
    s << (config_.kind == DetectorKind::ssd_onnx ? "ssd_onnx " : "yolo_darknet ")
      << config_.model_path << " " << config_.input_width << "x" << config_.input_height << " "
      << (use_cuda(config_) ? "cuda" : "cpu");
    return s.str();
  }

 private:
  std::vector<std::string> output_names() const {
    if (config_.kind == DetectorKind::ssd_onnx) return {"boxes", "scores"};
    return net_.getUnconnectedOutLayersNames();
  }

  cv::Mat blob(const cv::Mat& bgr) const {
    const cv::Size size(config_.input_width, config_.input_height);
    if (config_.kind == DetectorKind::ssd_onnx)  // RGB scaled to [-1, 1]
      return cv::dnn::blobFromImage(bgr, 1.0 / 127.5, size, cv::Scalar::all(127.5), true, false);
    return cv::dnn::blobFromImage(bgr, 1.0 / 255, size, cv::Scalar(), true, false);  // RGB 0..1
  }

  std::vector<detail::Candidate> decode_ssd(const std::vector<cv::Mat>& out) const {
    const cv::Mat& boxes = out.at(0);
    const cv::Mat& scores = out.at(1);
    const int n = static_cast<int>(anchors_.size());
    if (boxes.total() != std::size_t(n) * 4 || scores.dims != 3 || scores.size[1] != n)
      throw DetectorError("the SSD outputs do not match " + std::to_string(n) + " anchors of a " +
                          std::to_string(config_.input_width) + "x" +
                          std::to_string(config_.input_height) + " input");
    return detail::decode_ssd(boxes.ptr<float>(), scores.ptr<float>(), anchors_, scores.size[2],
                              config_.confidence_threshold);
  }

  std::vector<detail::Candidate> decode_yolo(const std::vector<cv::Mat>& out) const {
    std::vector<detail::Candidate> all;
    for (const cv::Mat& rows : out) {
      const auto c = detail::decode_yolo_rows(rows.ptr<float>(), rows.rows, rows.cols,
                                              config_.confidence_threshold);
      all.insert(all.end(), c.begin(), c.end());
    }
    return all;
  }

  DetectorConfig config_;
  std::vector<int> labels_;
  cv::dnn::Net net_;
  std::vector<std::string> outputs_;
  std::vector<detail::Anchor> anchors_;
};

}  // namespace

std::unique_ptr<Detector> make_detector(const DetectorConfig& config) {
  require_model_files(config);
  return std::make_unique<OpenCvDetector>(config);
}

}  // namespace semvtr
