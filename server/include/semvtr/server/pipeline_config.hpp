#pragma once
// The pipeline's settings: the mission's configuration, the stream rates, the video, the route
// writer's bounds and the control loop's timeouts.

#include <chrono>
#include <cstddef>
#include <string>

#include "semvtr/core/config.hpp"
#include "semvtr/storage/flight_store.hpp"

namespace semvtr::server {

struct PipelineConfig {
  Config mission = Config::named("default");  // for teaching, and repeats without a profile
  // Stream rates, Hz. Vision = detections, match and heatmap, at most once per observation.
  double state_hz = 5, telemetry_hz = 15, pose_hz = 15, control_hz = 15, vision_hz = 10;
  double video_fps = 10;
  int jpeg_quality = 70;         // MJPEG, 1..100
  int thumbnail_width_px = 320;  // keyframe thumbnails, scaled keeping the aspect ratio
  int thumbnail_quality = 75;
  int heatmap_max_rows = 120;
  std::chrono::milliseconds deadman{500};        // no stick for this long: hover
  std::chrono::milliseconds frame_timeout{200};  // next_frame wait, also the idle tick
  std::chrono::seconds takeoff_timeout{20};      // teach/repeat waiting for the drone to be up
  // The route writer thread's queue: keyframes waiting for the disk (one more aborts the teach),
  // and frames waiting for their thumbnail (beyond this a keyframe is stored without one).
  std::size_t writer_queue_keyframes = 256;
  std::size_t writer_queue_image_bytes = std::size_t(64) << 20;
  std::chrono::milliseconds route_close_timeout{5000};  // teach/stop waits this long for the manifest
  std::string world_name;                               // stored in route metadata when known
  // Every teach and repeat is recorded to DATA/flights/ (flight_store.hpp): its budget and
  // camera JPEG rate, and the JPEGs' size.
  bool record_flights = true;
  FlightStoreConfig flights;
  int flight_image_width_px = 320;
  int flight_image_quality = 60;
};

}  // namespace semvtr::server
