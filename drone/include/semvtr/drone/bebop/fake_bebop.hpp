#pragma once
// A process-local stand-in for a Bebop 2 on 127.0.0.1 only, on the drone's own ports by default
// (TCP 44444, UDP 54321, video from 5004/5005): it answers the handshake, acks,
// pings, applies PCMD to a Simulator, sends telemetry events as the real drone does (fact sheet
// §17), streams the simulator's camera view as RTP/H.264, and misbehaves on request so the
// driver's fault handling can be tested. `semvtr fake-bebop` runs one.
//
// Threads: start() starts one I/O thread and, with video, one encoding thread; stop() or the
// destructor ends them. Members are safe to call from any thread.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "semvtr/core/types.hpp"
#include "semvtr/drone/bebop/airframe.hpp"
#include "semvtr/drone/bebop/messages.hpp"
#include "semvtr/drone/vehicle.hpp"
#include "semvtr/drone/world.hpp"

namespace semvtr::bebop {

// How the video stream lets a receiver start (and recover from a lost picture).
enum class VideoRefresh {
  intra,  // as the Bebop: one IDR at the stream's start, then waves of intra refresh, each
          // announced by a recovery point SEI (x264 --intra-refresh); no IDR after the first
  idr,    // an IDR picture every key interval
};

struct FakeBebopOptions {
  World world = default_world();
  std::uint64_t seed = 1;
  // The real drone's fixed ports by default, since clients such as node-bebop hardcode them
  // rather than read the handshake reply. On 127.0.0.1; 0 = any free port (see use_free_ports).
  int port = kFakeDefaultPort;     // TCP handshake
  int c2d_port = kC2dDefaultPort;  // UDP, the controller's frames (named in the reply)
  int video_stream_port = 5004;    // UDP, RTP source of the video (named in the reply)
  int video_control_port = 5005;   // UDP, RTCP (the controller's receiver reports)
  // Faults, each 0..1, drawn per datagram (seeded, so a test replays).
  double drop_share = 0;          // datagrams lost, in both directions
  double duplicate_share = 0;     // sent datagrams sent twice
  double reorder_share = 0;       // sent datagrams held back and sent after the next one
  int refuse_status = 0;          // handshake status: 0 accepts, e.g. -3999 "already connected"
  int navdata_interval_ms = 200;  // the Bebop's states update at 5 Hz
  int ping_interval_ms = 500;
  int pcmd_hold_ms = 250;         // the last PCMD is applied this long, then hover
  int session_timeout_ms = 5000;  // nothing from the controller this long: session over
  int step_interval_ms = 20;      // simulator step
  // PCMD flies the airframe as on the drone: roll/pitch tilt it (percent of MaxTilt) against
  // drag, yaw and gaz are rates (airframe.hpp); the world's vehicle model is not used.
  AirframeConfig airframe;
  // The battery drains while airborne from battery_start_percent to 0 in battery_life_s (a
  // Bebop 2 flies about 25 minutes, fact sheet §15); set_battery / --battery pin it instead.
  double battery_life_s = 25 * 60;
  double battery_start_percent = 100;
  bool video = true;   // stream when the controller asks for it
  int video_fps = 30;  // the Bebop 2's stream (fact sheet §14), at the world's camera size
  // From rendering a picture to sending it: the drone's encoder and Wi-Fi (about 150-250 ms),
  // each picture drawn uniformly within latency +- jitter, never overtaking the one before.
  int video_latency_ms = 200;
  int video_latency_jitter_ms = 50;
  VideoRefresh video_refresh = VideoRefresh::intra;  // the drone's way by default
  int video_key_interval = 0;                        // pictures from one IDR or refresh wave to the next; 0: one second
  // Each session's first pictures are encoded but not sent: the controller joins a stream under
  // way (with intra refresh, possibly in the middle of a wave), as it does on the drone.
  int video_skip_frames = 0;
  int ack_timeout_ms = 150, ack_retries = 5;
  // AllStates reports CameraState.defaultCameraOrientationV2 (and the V1 default), as a Bebop 2
  // on firmware 4 does; false: only the V1 default, and OrientationV2 is ignored, as by an
  // older firmware.
  bool camera_orientation_v2 = true;
  int start_up_reply_ms = 0;  // answers AllSettings and AllStates this much later (a busy drone)

  static constexpr int kFakeDefaultPort = 44444;
  static constexpr int kC2dDefaultPort = 54321;

  // Every port any free one, for tests that run several fakes at once.
  FakeBebopOptions& use_free_ports() {
    port = c2d_port = video_stream_port = video_control_port = 0;
    return *this;
  }
};

struct FakeBebopStats {
  int handshakes = 0, refusals = 0, sessions_ended = 0;
  int takeoffs = 0, landings = 0, emergencies = 0, flat_trims = 0;
  int video_stream_mode = -1;        // the last VideoStreamMode asked for; -1 none
  std::uint64_t foreign_frames = 0;  // data frames on a buffer the drone does not read (dropped)
  int all_settings = 0, all_states = 0;
  int all_states_early = 0;     // AllStates that came before the fake had sent AllSettingsChanged
  int qos_mode_requested = -1;  // the last handshake's qos_mode (0 when it had none)
  int camera_v1_commands = 0, camera_v2_commands = 0;  // Orientation / OrientationV2 received
  std::uint64_t pcmds = 0;                             // PCMD commands received
  std::uint64_t nonzero_pcmds = 0;                     // of which not hover
  std::uint64_t pongs_received = 0, pings_received = 0;
  std::uint64_t duplicates_dropped = 0;  // retransmitted commands the fake saw twice
  std::uint64_t datagrams_dropped = 0;   // by drop_share or silence
  std::uint64_t video_frames_sent = 0;
  std::uint64_t receiver_reports = 0;  // RTCP receiver reports from the controller
  std::optional<Pcmd> last_pcmd;
  std::optional<float> max_tilt_deg, max_vertical_speed_mps, max_rotation_speed_dps;
  std::optional<float> camera_tilt_deg, camera_pan_deg;  // as last applied
  std::string current_date, current_time;
  bool video_enabled = false;
  bool connected = false;
};

class FakeBebop {
 public:
  explicit FakeBebop(FakeBebopOptions options);  // binds nothing until start()
  ~FakeBebop();
  FakeBebop(const FakeBebop&) = delete;
  FakeBebop& operator=(const FakeBebop&) = delete;

  void start();          // binds 127.0.0.1 (throws std::runtime_error when it cannot) and starts
  void stop();           // idempotent
  int port() const;      // the handshake port actually bound
  int c2d_port() const;  // the UDP port actually bound for the controller's frames

  // Faults that tests switch while running.
  void set_silent(bool silent);  // neither sends nor reads anything while true
  void set_drop_share(double share);
  void set_refuse_status(int status);
  void set_battery(double percent);  // overrides the simulated battery from now on
  void raise_alert(AlertCode alert);

  FakeBebopStats stats() const;
  Pose pose() const;  // ground truth
  FlyingState flying_state() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semvtr::bebop
