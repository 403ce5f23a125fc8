#include "detail/route_recorder.hpp"

#include <algorithm>
#include <cmath>

#include "detail/jpeg.hpp"

namespace semvtr::server::detail {

namespace {

std::size_t image_bytes(const cv::Mat& image) { return image.total() * image.elemSize(); }

bool finite(const Pose& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.yaw);
}

bool storable(const Detection& d) {
  return d.class_id >= 0 && d.class_id <= 255 && std::isfinite(d.confidence) && std::isfinite(d.box.x1) &&
         std::isfinite(d.box.y1) && std::isfinite(d.box.x2) && std::isfinite(d.box.y2);
}

void drop_if_not_finite(std::optional<double>& value, const char* what, std::vector<std::string>& notes) {
  if (!value || std::isfinite(*value)) return;
  value.reset();
  notes.push_back(std::string(what) + " not finite: stored without it");
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& line : lines) out += (out.empty() ? "" : "; ") + line;
  return out;
}

}  // namespace

std::optional<Keyframe> storable_keyframe(Keyframe k, std::vector<std::string>& notes) {
  if (!std::isfinite(k.timestamp_s)) {
    notes.push_back("its timestamp is not finite: not stored");
    return std::nullopt;
  }
  if (k.T_world_body && !finite(*k.T_world_body)) {
    k.T_world_body.reset();
    notes.push_back("pose not finite: stored without it");
  }
  drop_if_not_finite(k.heading_rad, "heading", notes);
  drop_if_not_finite(k.altitude_m, "altitude", notes);
  drop_if_not_finite(k.odometer_m, "odometer", notes);
  const std::size_t before = k.scene.objects.size();
  std::erase_if(k.scene.objects, [](const Detection& d) { return !storable(d); });
  if (k.scene.objects.size() != before)
    notes.push_back(std::to_string(before - k.scene.objects.size()) +
                    " objects with a non-finite box or confidence or a class id outside 0..255 dropped");
  return k;
}

RouteRecorder::RouteRecorder(std::unique_ptr<RouteWriter> writer, const RouteStore& store, std::string route_id,
                             RecorderConfig config)
    : writer_(std::move(writer)), store_(store), route_id_(std::move(route_id)), config_(config) {
  result_.written = writer_->count();
}

RouteRecorder::~RouteRecorder() { stop(); }

void RouteRecorder::start() {
  if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
}

void RouteRecorder::stop() {
  {
    std::lock_guard lock(mutex_);
    if (!ended_) queue_.push_back(Item{{}, {}, Item::Kind::stop, {}});
    ended_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool RouteRecorder::push(const Keyframe& keyframe, const cv::Mat& image) {
  {
    std::lock_guard lock(mutex_);
    if (ended_ || queued_keyframes_ >= config_.max_keyframes) return false;
    Item item{keyframe, {}, Item::Kind::keyframe, {}};
    if (queued_image_bytes_ + image_bytes(image) <= config_.max_image_bytes) {
      item.image = image;
      queued_image_bytes_ += image_bytes(image);
    } else {
      warn_once(warned_queue_, "the disk is behind: keyframe " + std::to_string(result_.written + queued_keyframes_) +
                                   " and later ones may be stored without a thumbnail (reported once)");
    }
    queue_.push_back(std::move(item));
    ++queued_keyframes_;
  }
  cv_.notify_all();
  return true;
}

void RouteRecorder::close(nlohmann::json metadata) {
  {
    std::lock_guard lock(mutex_);
    if (ended_) return;
    queue_.push_back(Item{{}, {}, Item::Kind::close, std::move(metadata)});
    ended_ = true;
  }
  cv_.notify_all();
}

bool RouteRecorder::wait_closed(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, timeout, [this] { return closed_; });
}

std::int64_t RouteRecorder::written() const {
  std::lock_guard lock(mutex_);
  return result_.written;
}

std::int64_t RouteRecorder::queued() const {
  std::lock_guard lock(mutex_);
  return static_cast<std::int64_t>(queued_keyframes_);
}

std::optional<std::string> RouteRecorder::fault() const {
  std::lock_guard lock(mutex_);
  return result_.fault;
}

RecorderResult RouteRecorder::result() const {
  std::lock_guard lock(mutex_);
  return result_;
}

std::vector<std::string> RouteRecorder::take_warnings() {
  std::lock_guard lock(mutex_);
  return std::exchange(warnings_, {});
}

void RouteRecorder::warn_once(bool& warned, const std::string& message) {
  if (!warned) warnings_.push_back("route " + route_id_ + ": " + message);
  warned = true;
}

void RouteRecorder::run() {
  for (;;) {
    const Item item = pop();
    if (item.kind == Item::Kind::keyframe) {
      write(item);
      std::lock_guard lock(mutex_);
      --queued_keyframes_;
      queued_image_bytes_ -= image_bytes(item.image);
      continue;
    }
    if (item.kind == Item::Kind::close) finish(item.metadata);
    std::lock_guard lock(mutex_);
    closed_ = true;
    cv_.notify_all();
    return;
  }
}

RouteRecorder::Item RouteRecorder::pop() {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [this] { return !queue_.empty(); });
  Item item = std::move(queue_.front());
  queue_.pop_front();
  return item;
}

void RouteRecorder::write(const Item& item) {
  if (fault()) return;  // nothing after a fault: the disk holds exactly what came before it
  const std::int64_t index = writer_->count();
  std::vector<std::string> notes;
  const std::optional<Keyframe> keyframe = storable_keyframe(item.keyframe, notes);
  if (!notes.empty()) {
    std::lock_guard lock(mutex_);
    warn_once(warned_sanitized_,
              "keyframe " + std::to_string(index) + ": " + joined(notes) + " (non-finite telemetry is reported once)");
  }
  if (!keyframe) return;
  try {
    if (!store_.exists(route_id_))  // appends would go to a deleted file
      throw StoreError(StoreError::Kind::not_found, "the route folder was removed while being taught");
    append(*keyframe, item.image);
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    result_.fault = "cannot write keyframe " + std::to_string(index) + ": " + e.what();
  }
  std::lock_guard lock(mutex_);
  result_.written = writer_->count();
}

// With its thumbnail, else alone: a thumbnail that cannot be stored does not cost the keyframe.
void RouteRecorder::append(const Keyframe& keyframe, const cv::Mat& image) {
  std::string thumbnail_error;
  try {
    const std::vector<std::uint8_t> jpeg = thumbnail_jpeg(image, config_.thumbnail_width_px, config_.thumbnail_quality);
    writer_->append(keyframe, jpeg);
    return;
  } catch (const std::exception& e) {
    if (image.empty()) throw;
    thumbnail_error = e.what();
  }
  writer_->append(keyframe, {});  // a failed append leaves the file at its last whole record
  std::lock_guard lock(mutex_);
  warn_once(warned_thumbnail_, "keyframe " + std::to_string(writer_->count() - 1) + " stored without its thumbnail (" +
                                   thumbnail_error + "); reported once");
}

void RouteRecorder::finish(const nlohmann::json& metadata) {
  try {
    RouteManifest manifest = writer_->finish(metadata);
    std::lock_guard lock(mutex_);
    result_.manifest = std::move(manifest);
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    result_.finish_error = e.what();
  }
}

}  // namespace semvtr::server::detail
