// Time to the first picture when the driver joins the fake Bebop's stream under way: the fake
// leaves out each session's first N pictures (FakeBebopOptions::video_skip_frames), so the link
// joins N pictures into the stream, at every fifth picture of a key interval. Per trial: the
// pictures sent and the wall time from the first one sent to the first one decoded.
//
// usage: video_first_picture [intra|idr|both] (a table on stdout; about 2 s a trial)

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "semvtr/drone/bebop/bebop_link.hpp"
#include "semvtr/drone/bebop/fake_bebop.hpp"

using namespace semvtr;
using namespace semvtr::bebop;
using Clock = std::chrono::steady_clock;

namespace {

struct Trial {
  double seconds = -1;
  std::uint64_t pictures = 0;
};

template <class Pred> bool wait_for(Pred done, std::chrono::seconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!done()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

Trial run(VideoRefresh refresh, int skip) {
  FakeBebopOptions o;
  o.use_free_ports();
  o.video_refresh = refresh;
  o.video_skip_frames = skip;
  FakeBebop fake(o);
  fake.start();
  BebopConfig c;
  c.address = "127.0.0.1";
  c.discovery_port = fake.port();
  c.d2c_port = c.video_port = 0;
  BebopLink link(c);
  link.connect();
  Trial t;
  if (!wait_for([&] { return fake.stats().video_frames_sent >= 1; }, std::chrono::seconds(10))) return t;
  const auto joined = Clock::now();
  if (!wait_for([&] { return link.frames_decoded() >= 1; }, std::chrono::seconds(10))) return t;
  t.seconds = std::chrono::duration<double>(Clock::now() - joined).count();
  t.pictures = fake.stats().video_frames_sent;
  return t;
}

void table(VideoRefresh refresh, const char* name) {
  const int interval = FakeBebopOptions{}.video_fps;  // the default key interval: one second
  std::vector<double> times;
  for (int offset = 0; offset < interval; offset += 5) {
    const Trial t = run(refresh, interval + offset);
    std::printf("| %s | %d | %llu | %.3f |\n", name, offset, static_cast<unsigned long long>(t.pictures), t.seconds);
    times.push_back(t.seconds);
  }
  std::sort(times.begin(), times.end());
  std::printf("| %s | min / median / max | | %.3f / %.3f / %.3f |\n", name, times.front(), times[times.size() / 2],
              times.back());
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "both";
  std::printf("| refresh | joined at (pictures into a key interval) | pictures sent | seconds |\n|---|---|---|---|\n");
  if (mode != "idr") table(VideoRefresh::intra, "intra");
  if (mode != "intra") table(VideoRefresh::idr, "idr");
}
