// semvtr fake-bebop: a Bebop 2 stand-in on 127.0.0.1 that flies the simulator.

#include <csignal>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "semvtr/drone/bebop/fake_bebop.hpp"
#include "semvtr/drone/world.hpp"

namespace semvtr::app {
namespace {

constexpr const char* kFakeBebopHelp =
    "usage: semvtr fake-bebop [--world FILE|NAME] [--port N] [--c2d-port N] [--video-port N]\n"
    "                         [--seed N] [--no-video] [--fps N] [--video-refresh intra|idr]\n"
    "                         [--key-interval N] [--video-skip N] [--video-latency-ms MS]\n"
    "                         [--video-jitter-ms MS] [--battery PERCENT] [--battery-life-s S]\n"
    "                         [--drop SHARE] [--duplicate SHARE] [--reorder SHARE]\n"
    "                         [--refuse STATUS] [--camera-v1] [--drag PER_S] [--print-pose MS]\n"
    "Behaves like a Parrot Bebop 2 on 127.0.0.1 only, on the drone's own ports: the handshake\n"
    "on TCP --port (default 44444), the controller's ARSDK3 frames on UDP --c2d-port (default\n"
    "54321), RTP/H.264 video of the simulated camera from UDP --video-port (default 5004; RTCP\n"
    "on the next port) to the ports the controller asks for. Port 0 picks a free one (printed;\n"
    "for running several fakes at once). Flies the simulator in --world (a world file, or a\n"
    "built-in NAME / builtin:NAME; default sfu-arena). --video-refresh intra (default) streams as\n"
    "the Bebop: one IDR, then waves of intra refresh with recovery point SEIs; idr sends an IDR\n"
    "picture instead; either every --key-interval pictures (default: --fps, one second).\n"
    "--video-skip N leaves out each session's first N pictures (joining a stream under way).\n"
    "--video-latency-ms (default 200) +- --video-jitter-ms (default 50) delays each picture from\n"
    "its rendering to its sending, as the drone's encoder and Wi-Fi do. PCMD tilts the airframe\n"
    "(percent of MaxTilt) against a linear --drag (default 0.35 per second, the driver's\n"
    "assumption; the real one is unmeasured) as on the drone. The battery drains in --battery-life-s\n"
    "of flight (default 1500, 25 min); --battery pins the battery level (at 20 % or less the\n"
    "low_battery alert). Faults for testing: --drop / --duplicate / --reorder a share\n"
    "(0..1) of datagrams, --refuse every handshake with a status such as -3999. --camera-v1\n"
    "reports only the V1 default camera orientation and ignores OrientationV2 (older\n"
    "firmware). --print-pose\n"
    "prints the true pose every MS milliseconds, as \"pose x=.. y=.. z=.. yaw=.. state=..\"\n"
    "(metres, radians), for scripts that steer or judge a flight. Connect with: semvtr serve\n"
    "--drone bebop --bebop-address 127.0.0.1. Stops on Ctrl-C.\n";

double share(const std::string& flag, const std::string& v) {
  const double s = std::stod(v);
  if (s < 0 || s > 1) throw std::invalid_argument(flag + " expects a share 0..1, got " + v);
  return s;
}

struct FakeBebopArgs {
  bebop::FakeBebopOptions options;
  int print_pose_ms = 0;  // 0: never
  std::optional<double> battery_percent;
};

int port_value(const std::string& flag, const std::string& v, int highest = 65535) {
  const int port = std::stoi(v);
  if (port < 0 || port > highest)
    throw std::invalid_argument(flag + " must be 0..." + std::to_string(highest) + ", got " + v);
  return port;
}

bebop::VideoRefresh refresh_value(const std::string& v) {
  if (v == "intra") return bebop::VideoRefresh::intra;
  if (v == "idr") return bebop::VideoRefresh::idr;
  throw std::invalid_argument("--video-refresh expects intra or idr, got " + v);
}

int count_value(const std::string& flag, const std::string& v, int lowest) {
  const int n = std::stoi(v);
  if (n < lowest) throw std::invalid_argument(flag + " must be at least " + std::to_string(lowest) + ", got " + v);
  return n;
}

FakeBebopArgs parse(const Args& args) {
  FakeBebopArgs out;
  bebop::FakeBebopOptions& o = out.options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
      return args[++i];
    };
    if (a == "--world")
      o.world = world_named(value());
    else if (a == "--port")
      o.port = port_value(a, value());
    else if (a == "--c2d-port")
      o.c2d_port = port_value(a, value());
    else if (a == "--video-port") {
      o.video_stream_port = port_value(a, value(), 65534);  // RTCP on the next one
      o.video_control_port = o.video_stream_port == 0 ? 0 : o.video_stream_port + 1;
    } else if (a == "--battery") {
      out.battery_percent = std::stod(value());
      if (*out.battery_percent < 0 || *out.battery_percent > 100)
        throw std::invalid_argument("--battery must be 0..100 percent");
    } else if (a == "--seed")
      o.seed = std::stoull(value());
    else if (a == "--no-video")
      o.video = false;
    else if (a == "--fps")
      o.video_fps = std::stoi(value());
    else if (a == "--video-refresh")
      o.video_refresh = refresh_value(value());
    else if (a == "--key-interval")
      o.video_key_interval = count_value(a, value(), 1);
    else if (a == "--video-skip")
      o.video_skip_frames = count_value(a, value(), 0);
    else if (a == "--video-latency-ms")
      o.video_latency_ms = count_value(a, value(), 0);
    else if (a == "--video-jitter-ms")
      o.video_latency_jitter_ms = count_value(a, value(), 0);
    else if (a == "--battery-life-s") {
      o.battery_life_s = std::stod(value());
      if (!(o.battery_life_s > 0)) throw std::invalid_argument("--battery-life-s must be > 0 seconds");
    } else if (a == "--drop")
      o.drop_share = share(a, value());
    else if (a == "--duplicate")
      o.duplicate_share = share(a, value());
    else if (a == "--reorder")
      o.reorder_share = share(a, value());
    else if (a == "--refuse")
      o.refuse_status = std::stoi(value());
    else if (a == "--drag") {
      o.airframe.drag_per_s = std::stod(value());
      if (!(o.airframe.drag_per_s > 0)) throw std::invalid_argument("--drag must be > 0 per second");
    } else if (a == "--camera-v1")
      o.camera_orientation_v2 = false;
    else if (a == "--print-pose")
      out.print_pose_ms = std::stoi(value());
    else
      throw std::invalid_argument("unknown argument '" + a + "' (see --help)");
  }
  if (out.print_pose_ms < 0) throw std::invalid_argument("--print-pose must be >= 0 milliseconds");
  if (o.video_fps < 1 || o.video_fps > 60) throw std::invalid_argument("--fps must be 1..60");
  return out;
}

void print_pose(const bebop::FakeBebop& fake) {
  const Pose p = fake.pose();
  std::cout << "pose x=" << p.x << " y=" << p.y << " z=" << p.z << " yaw=" << p.yaw
            << " state=" << to_string(fake.flying_state()) << std::endl;
}

// The next stop signal; meanwhile the pose every `print_pose_ms` when that is > 0.
int wait_for_stop(const sigset_t& signals, const bebop::FakeBebop& fake, int print_pose_ms) {
  if (print_pose_ms == 0) {
    int signal = 0;
    sigwait(&signals, &signal);
    return signal;
  }
  const timespec period{print_pose_ms / 1000, (print_pose_ms % 1000) * 1'000'000L};
  for (;;) {
    const int signal = sigtimedwait(&signals, nullptr, &period);
    if (signal > 0) return signal;
    print_pose(fake);
  }
}

}  // namespace

int run_fake_bebop(const Args& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << kFakeBebopHelp;
    return 0;
  }
  const FakeBebopArgs parsed = parse(args);
  const bebop::FakeBebopOptions& options = parsed.options;
  // Block the stop signals in every thread (the fake's threads inherit the mask), then wait.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  bebop::FakeBebop fake(options);
  fake.start();
  if (parsed.battery_percent) fake.set_battery(*parsed.battery_percent);
  std::cout << "fake Bebop 2 flying '" << options.world.name << "' on 127.0.0.1:" << fake.port() << " (UDP "
            << fake.c2d_port() << " for the controller's frames)" << (options.video ? " with video" : "")
            << "; Ctrl-C stops it" << std::endl;
  wait_for_stop(stop_signals, fake, parsed.print_pose_ms);
  fake.stop();
  const auto s = fake.stats();
  std::cout << "fake Bebop stopped: " << s.handshakes << " handshakes, " << s.pcmds << " PCMDs (" << s.nonzero_pcmds
            << " not hover), " << s.takeoffs << " take-offs, " << s.landings << " landings, " << s.video_frames_sent
            << " video frames sent" << std::endl;
  return 0;
}

}  // namespace semvtr::app
