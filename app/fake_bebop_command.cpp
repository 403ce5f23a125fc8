// semvtr fake-bebop: a Bebop 2 stand-in on 127.0.0.1 that flies the simulator.

#include <csignal>
#include <iostream>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "semvtr/drone/bebop/fake_bebop.hpp"
#include "semvtr/drone/world.hpp"

namespace semvtr::app {
namespace {

constexpr const char* kFakeBebopHelp =
    "usage: semvtr fake-bebop [--world FILE|NAME] [--port N] [--seed N] [--no-video] [--fps N]\n"
    "                         [--drop SHARE] [--duplicate SHARE] [--reorder SHARE]\n"
    "                         [--refuse STATUS]\n"
    "Behaves like a Parrot Bebop 2 on 127.0.0.1 only (handshake on TCP --port, default 44444;\n"
    "ARSDK3 commands and events over UDP; RTP/H.264 video of the simulated camera), flying the\n"
    "simulator in --world (a world file, or a built-in name; default sfu-arena). Faults for\n"
    "testing: --drop / --duplicate / --reorder a share (0..1) of datagrams, --refuse every\n"
    "handshake with a status such as -3999. Connect with: semvtr serve --drone bebop\n"
    "--bebop-address 127.0.0.1. Stops on Ctrl-C.\n";

double share(const std::string& flag, const std::string& v) {
  const double s = std::stod(v);
  if (s < 0 || s > 1) throw std::invalid_argument(flag + " expects a share 0..1, got " + v);
  return s;
}

World world_named(const std::string& w) {
  if (w.find('/') != std::string::npos || w.ends_with(".json")) return load_world(w);
  return builtin_world(w);
}

bebop::FakeBebopOptions parse(const Args& args) {
  bebop::FakeBebopOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
      return args[++i];
    };
    if (a == "--world") o.world = world_named(value());
    else if (a == "--port") o.port = std::stoi(value());
    else if (a == "--seed") o.seed = std::stoull(value());
    else if (a == "--no-video") o.video = false;
    else if (a == "--fps") o.video_fps = std::stoi(value());
    else if (a == "--drop") o.drop_share = share(a, value());
    else if (a == "--duplicate") o.duplicate_share = share(a, value());
    else if (a == "--reorder") o.reorder_share = share(a, value());
    else if (a == "--refuse") o.refuse_status = std::stoi(value());
    else throw std::invalid_argument("unknown argument '" + a + "' (see --help)");
  }
  if (o.port < 1 || o.port > 65535) throw std::invalid_argument("--port must be 1..65535");
  if (o.video_fps < 1 || o.video_fps > 60) throw std::invalid_argument("--fps must be 1..60");
  return o;
}

}  // namespace

int run_fake_bebop(const Args& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << kFakeBebopHelp;
    return 0;
  }
  const bebop::FakeBebopOptions options = parse(args);
  // Block the stop signals in every thread (the fake's threads inherit the mask), then wait.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  bebop::FakeBebop fake(options);
  fake.start();
  std::cout << "fake Bebop 2 flying '" << options.world.name << "' on 127.0.0.1:" << fake.port()
            << (options.video ? " with video" : "") << "; Ctrl-C stops it" << std::endl;
  int signal = 0;
  sigwait(&stop_signals, &signal);
  fake.stop();
  const auto s = fake.stats();
  std::cout << "fake Bebop stopped: " << s.handshakes << " handshakes, " << s.pcmds << " PCMDs, "
            << s.video_frames_sent << " video frames sent" << std::endl;
  return 0;
}

}  // namespace semvtr::app
