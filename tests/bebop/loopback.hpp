#pragma once
// A fake Bebop and a driver talking to it over 127.0.0.1, for the link tests.

#include <algorithm>
#include <chrono>
#include <thread>

#include <opencv2/core.hpp>

#include "semvtr/drone/bebop/bebop_link.hpp"
#include "semvtr/drone/bebop/fake_bebop.hpp"
#include "semvtr/drone/simulator.hpp"

namespace semvtr::bebop::testing {

inline FakeBebopOptions fake_options() {
  FakeBebopOptions o;
  o.use_free_ports();  // several fakes run at once under ctest -j
  o.video = false;
  o.world.camera.width_px = 160;  // small pictures keep the video tests cheap
  o.world.camera.height_px = 96;
  return o;
}

// The fake with its camera on, at `fps` pictures a second.
inline FakeBebopOptions video_options(int fps) {
  FakeBebopOptions o = fake_options();
  o.video = true;
  o.video_fps = fps;
  return o;
}

inline BebopConfig link_config(const FakeBebop& fake) {
  BebopConfig c;
  c.address = "127.0.0.1";  // never the real drone's address in a test
  c.discovery_port = fake.port();
  c.d2c_port = 0;
  c.video_port = 0;
  c.video = false;
  c.handshake_timeout_ms = 2000;
  return c;
}

// A link that asks the fake for its video.
inline BebopConfig video_link_config(const FakeBebop& fake) {
  BebopConfig c = link_config(fake);
  c.video = true;
  return c;
}

// How far a decoded picture is from the simulator's view at the fake's true pose: the largest
// mean absolute difference of a colour channel (0..255); coding loss alone stays well under 12.
inline double difference_from_view(const FakeBebopOptions& o, const FakeBebop& fake, const cv::Mat& picture) {
  Simulator reference(o.world, o.seed);
  reference.set_pose(fake.pose());
  const cv::Mat expected = reference.render();
  if (expected.size() != picture.size()) return 255;
  cv::Mat diff;
  cv::absdiff(expected, picture, diff);
  const cv::Scalar m = cv::mean(diff);
  return std::max({m[0], m[1], m[2]});
}

// Polls `done` every 10 ms until it holds or `timeout` passes.
template <class Pred> bool eventually(Pred done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// The next decoded picture (not a telemetry-only frame), or none within `timeout`.
inline std::optional<Frame> next_picture(BebopLink& link, std::chrono::milliseconds timeout) {
  std::optional<Frame> frame;
  const bool got = eventually(
      [&] {
        frame = link.next_frame(std::chrono::milliseconds(5));
        return frame && !frame->image.empty();
      },
      timeout);
  return got ? frame : std::nullopt;
}

}  // namespace semvtr::bebop::testing
