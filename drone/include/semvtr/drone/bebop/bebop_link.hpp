#pragma once
// A Parrot Bebop 2 over its own protocol (ARSDK3), without any Parrot library: the handshake on
// TCP 44444, commands and events over UDP, video as RTP/H.264 decoded with libavcodec.
// See docs/bebop.md for connecting a real drone and what happens on faults.
//
// Threads: connect() starts one I/O thread (commands, events, the 25 ms PCMD loop) and, with
// video, one decoding thread; close() or the destructor stops them. Every public member but
// connect() and close() is safe to call from any thread. Commands given before connect() or
// after close() are dropped (a take-off must never fire later); a closed link stays closed.
//
// Start-up (libARController's order): date and time, AllSettings; AllStates once the drone has
// sent AllSettingsChanged; the link is ready (LinkState::connected) on AllStatesChanged, and
// only then are our limits, the video and the camera orientation sent. Until the drone has
// said, the telemetry's battery and flying state are unknown.
//
// Safety: a command older than command_fresh_ms is replaced by hover, and so is every command
// while the link is not connected; emergency() goes out on its own buffer ahead of everything
// else and is retried until the drone acknowledges it. When nothing has been received for
// link_timeout_ms the link is lost: link_ok() is false and link_lost() latches true, so a mission
// aborts (the drone itself hovers without a link). Frames again within reconnect_after_ms
// resume the session; after that the link shakes hands again every reconnect_interval_ms and
// asks for the settings and states again. Commands given while lost or reconnecting are
// dropped, never sent on the next session; nothing resumes a mission (the server's business).

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "semvtr/drone/bebop/airframe.hpp"
#include "semvtr/drone/bebop/events.hpp"
#include "semvtr/drone/bebop/handshake.hpp"
#include "semvtr/drone/bebop/network.hpp"
#include "semvtr/drone/bebop/speed_loop.hpp"
#include "semvtr/drone/vehicle.hpp"

namespace semvtr::bebop {

struct BebopConfig {
  std::string address = "192.168.42.1";        // the Bebop's own Wi-Fi access point
  int discovery_port = kDefaultDiscoveryPort;  // TCP handshake
  int d2c_port = 43210;                        // UDP port we listen on for the drone; 0 = any free port
  bool video = true;                           // ask for and decode the RTP/H.264 stream
  int video_port = 55004;                      // RTP port we listen on (RTCP is the next one); 0 = any free
  std::string controller_name = "semvtr";
  int handshake_timeout_ms = 5000;     // connect, send, reply (libARDiscovery: 5 s per step)
  int pcmd_interval_ms = 25;           // Parrot's controllers send PCMD every 25 ms
  int command_fresh_ms = 500;          // a command older than this is replaced by hover
  int link_timeout_ms = 2000;          // nothing received this long: link lost (ARNetworkAL: 5 s)
  int reconnect_after_ms = 5000;       // silent this long: a new handshake (the drone's own 5 s)
  int reconnect_interval_ms = 1000;    // between handshake attempts while reconnecting
  int ack_timeout_ms = 150;            // resend an unacknowledged command after this long
  int ack_retries = 5;                 // resends before a command is dropped (AllStates: forever)
  int ping_interval_ms = 500;          // our pings, for the round-trip time
  double max_tilt_deg = 10;            // sent on connect; PCMD roll/pitch are percent of it
  double max_vertical_speed_mps = 1;   // sent on connect; PCMD gaz is percent of it
  double max_rotation_speed_dps = 90;  // sent on connect; PCMD yaw is percent of it
  // What a command of 1.0 asks for: this speed forward / sideways / up (the simulator's vehicle's,
  // so the tuned figures carry over), flown as the tilt whose terminal speed it is (airframe.hpp).
  double max_speed_mps = 1;
  double airframe_drag_per_s = AirframeConfig{}.drag_per_s;  // the airframe's drag, 1/s
  // Closes the loop on the drone's reported speed while it flies (speed_loop.hpp): the speed
  // follows a command in about 0.35 s instead of the drag's 1 / 0.35 s.
  SpeedLoopConfig speed_loop;
  double camera_tilt_deg = 0;  // virtual camera, sent on connect (negative looks down)
  double camera_pan_deg = 0;
  double low_battery_percent = 20;                    // at or below: the "low_battery" alert
  int camera_width_px = 856, camera_height_px = 480;  // until the first decoded frame says
};

// Every key optional (missing keys keep the defaults); an unknown key or a wrong type throws
// std::invalid_argument naming the key, e.g. "bebop.link_timeout_ms".
BebopConfig bebop_config_from_json(const nlohmann::json& json);
nlohmann::json to_json(const BebopConfig& config);

class BebopLink final : public Vehicle {
 public:
  explicit BebopLink(BebopConfig config);  // no I/O until connect()
  ~BebopLink() override;
  BebopLink(const BebopLink&) = delete;
  BebopLink& operator=(const BebopLink&) = delete;

  // Handshake, UDP channels, then the start-up sequence (above). Throws BebopError saying
  // what failed: unreachable, no reply in time, refused (with the drone's reason), bad reply.
  // Only the first handshake throws; later ones are the link's own (reconnection).
  void connect();
  // Sends a last hover, stops the threads and closes the sockets. Idempotent.
  void close();
  // Waits until the link is connected: the drone has answered AllSettings and AllStates.
  bool wait_ready(std::chrono::milliseconds timeout);

  // Vehicle
  void takeoff() override;
  void land() override;
  void emergency() override;
  void command(const VelocityCommand& command) override;
  // The latest decoded picture (latest wins); without video, a telemetry-only frame each time
  // navdata arrives.
  std::optional<Frame> next_frame(std::chrono::milliseconds timeout) override;
  Telemetry telemetry() const override;
  CameraSize camera() const override;
  std::string describe() const override;  // "Bebop 2 at 192.168.42.1"

  void flat_trim();
  void set_max_tilt(double degrees);
  void set_max_vertical_speed(double mps);
  void set_max_rotation_speed(double dps);
  // Absolute virtual-camera angles (the drone saturates them to its limits): OrientationV2 when
  // the drone reported defaultCameraOrientationV2, else Orientation in whole degrees.
  // These setters are remembered and sent again on every new session.
  void set_camera_orientation(double tilt_deg, double pan_deg);
  void set_video(bool on);

  // True once the link was lost since connect() (stays true: the mission must abort).
  bool link_lost() const;
  LinkState link_state() const;
  int reconnections() const;                 // new sessions after a lost link
  std::string last_reconnect_error() const;  // why the last attempt failed; empty once back
  DroneState state() const;
  NetworkStats network_stats() const;
  std::uint64_t frames_decoded() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semvtr::bebop
