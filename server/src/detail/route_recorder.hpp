#pragma once
// Writes a route being taught off the control thread. Keyframes (with the frame to thumbnail)
// go through a bounded queue to one writer thread that owns the RouteWriter: it encodes the
// thumbnail, appends the record (fdatasync'd) and, at the end of stream, writes the manifest.
// The control loop only queues and polls: it never waits on the disk.
//
// Bounds: at most `max_keyframes` keyframes wait; a keyframe that does not fit is refused
// (push() returns false, the caller aborts the teach: never a silent loss). Images waiting for
// their thumbnail take at most `max_image_bytes`; beyond that a keyframe is queued without its
// thumbnail (the thumbnail is dropped first, never the keyframe), with a warning.
// The first failed write is a fault (fault()); later keyframes are not written, so what is on
// disk is every keyframe before the fault. A thumbnail that cannot be written is dropped with a
// warning and its keyframe written alone, unless the route folder is gone (then a fault).

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>

#include "semvtr/storage/route_store.hpp"

namespace semvtr::server::detail {

struct RecorderConfig {
  std::size_t max_keyframes = 256;          // queued, not yet written
  std::size_t max_image_bytes = 64u << 20;  // frames waiting for their thumbnail
  int thumbnail_width_px = 320;
  int thumbnail_quality = 75;
};

// How a closed route ended on disk.
struct RecorderResult {
  std::int64_t written = 0;                 // keyframes on disk
  std::optional<RouteManifest> manifest;    // when the manifest was written
  std::optional<std::string> fault;         // the first keyframe write that failed
  std::optional<std::string> finish_error;  // why the manifest could not be written
};

// A keyframe as it can be stored: non-finite pose, heading or altitude dropped (unknown),
// objects with a non-finite box or confidence or a class id outside 0..255 dropped. Empty when
// it cannot be stored at all (a non-finite timestamp). `notes` gets one line per change.
std::optional<Keyframe> storable_keyframe(Keyframe keyframe, std::vector<std::string>& notes);

class RouteRecorder {
 public:
  // `store` and `route_id`: to tell a removed route from a failed thumbnail.
  RouteRecorder(std::unique_ptr<RouteWriter> writer, const RouteStore& store, std::string route_id,
                RecorderConfig config);
  ~RouteRecorder();  // stop()
  RouteRecorder(const RouteRecorder&) = delete;
  RouteRecorder& operator=(const RouteRecorder&) = delete;

  void start();  // starts the writer thread
  // Writes what is queued without the manifest (the route stays loadable, unfinished) unless
  // close() came first, and joins the thread. Idempotent.
  void stop();

  // Queues a keyframe and the frame to thumbnail (may be empty). False when the queue is full
  // or closed: nothing was queued.
  bool push(const Keyframe& keyframe, const cv::Mat& image);
  // End of stream: once the queue is written, the manifest is, with `metadata` merged in.
  void close(nlohmann::json metadata);
  // Waits until close()'s manifest was written or failed (true), at most `timeout`.
  bool wait_closed(std::chrono::milliseconds timeout);

  std::int64_t written() const;  // keyframes on disk (fdatasync'd)
  std::int64_t queued() const;   // keyframes waiting to be written
  std::optional<std::string> fault() const;
  RecorderResult result() const;
  std::vector<std::string> take_warnings();  // new since the last call, for the operator's log

 private:
  struct Item {
    Keyframe keyframe;
    cv::Mat image;
    enum class Kind { keyframe, close, stop } kind;  // close and stop end the stream
    nlohmann::json metadata;                         // close: merged into the manifest
  };
  void run();
  Item pop();
  void write(const Item& item);
  void append(const Keyframe& keyframe, const cv::Mat& image);
  void finish(const nlohmann::json& metadata);
  void warn_once(bool& warned, const std::string& message);  // under mutex_

  std::unique_ptr<RouteWriter> writer_;  // the writer thread's alone once started
  const RouteStore& store_;
  const std::string route_id_;
  const RecorderConfig config_;

  mutable std::mutex mutex_;  // everything below
  std::condition_variable cv_;
  std::deque<Item> queue_;
  std::size_t queued_keyframes_ = 0, queued_image_bytes_ = 0;
  bool ended_ = false;   // an end of stream is queued
  bool closed_ = false;  // the end of stream was handled (the thread is done)
  RecorderResult result_;
  std::vector<std::string> warnings_;
  bool warned_thumbnail_ = false, warned_queue_ = false, warned_sanitized_ = false;
  std::thread thread_;
};

}  // namespace semvtr::server::detail
