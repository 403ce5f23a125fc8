// After a lost link the driver shakes hands again by itself and asks for the drone's state
// again; nothing it was told while the link was down is sent on the new session.
#include <catch2/catch.hpp>

#include <algorithm>

#include "loopback.hpp"

using namespace semvtr;
using namespace semvtr::bebop;
using namespace semvtr::bebop::testing;
using namespace std::chrono_literals;

namespace {

// A fake on the ports another one had: the drone switched off and on again.
FakeBebopOptions same_ports(const FakeBebop& before) {
  FakeBebopOptions o = fake_options();
  o.port = before.port();
  o.c2d_port = before.c2d_port();
  return o;
}

BebopConfig quick_reconnect(const FakeBebop& fake) {
  BebopConfig c = link_config(fake);
  c.link_timeout_ms = 300;
  c.reconnect_after_ms = 600;
  c.reconnect_interval_ms = 200;
  c.max_tilt_deg = 12;
  return c;
}

}  // namespace

TEST_CASE("a drone that goes away and comes back on its ports is reconnected with its state asked again",
          "[bebop][link][reconnect]") {
  auto first = std::make_unique<FakeBebop>(fake_options());
  first->start();
  const FakeBebopOptions again = same_ports(*first);
  BebopLink link(quick_reconnect(*first));
  link.connect();
  REQUIRE(link.wait_ready(3s));
  first->set_battery(64);
  REQUIRE(eventually([&] { return link.telemetry().battery_percent == 64.0; }, 2s));

  first.reset();  // the drone is gone
  REQUIRE(eventually([&] { return link.link_state() == LinkState::lost; }, 2s));
  CHECK_FALSE(link.telemetry().link_ok());
  CHECK(link.link_lost());
  REQUIRE(eventually([&] { return link.link_state() == LinkState::reconnecting; }, 2s));
  // While reconnecting the drone's state is not known, and nothing is sent for later.
  CHECK_FALSE(link.telemetry().battery_percent.has_value());
  CHECK(link.telemetry().flying_state == FlyingState::unknown);
  link.takeoff();
  link.set_max_tilt(14);               // remembered for the next session, not queued on this one
  std::this_thread::sleep_for(500ms);  // a few failed attempts (connection refused)
  CHECK_FALSE(link.last_reconnect_error().empty());

  FakeBebop second(again);
  second.start();
  REQUIRE(link.wait_ready(5s));
  CHECK(link.reconnections() == 1);
  CHECK(link.last_reconnect_error().empty());
  const FakeBebopStats s = second.stats();
  CHECK(s.handshakes == 1);
  CHECK(s.all_settings == 1);
  CHECK(s.all_states == 1);
  CHECK(link.telemetry().link_ok());
  CHECK(link.telemetry().flying_state == FlyingState::landed);  // from the new AllStates
  REQUIRE(eventually([&] { return second.stats().max_tilt_deg.has_value(); }, 2s));
  CHECK(*second.stats().max_tilt_deg == Approx(14));
  std::this_thread::sleep_for(300ms);
  CHECK(second.stats().takeoffs == 0);  // the take-off given while the link was down never fires
  CHECK(second.flying_state() == FlyingState::landed);
  CHECK(link.link_lost());  // still latched: the mission that was running stays aborted
}

TEST_CASE("a drone that falls silent is reconnected once its own session has expired", "[bebop][link][reconnect]") {
  FakeBebopOptions o = fake_options();
  o.session_timeout_ms = 500;  // the drone's own link timeout (5 s on the Bebop)
  FakeBebop fake(o);
  fake.start();
  BebopLink link(quick_reconnect(fake));
  link.connect();
  REQUIRE(link.wait_ready(3s));
  fake.set_silent(true);
  REQUIRE(eventually([&] { return link.link_state() == LinkState::reconnecting; }, 3s));
  fake.set_silent(false);
  // The fake refuses (-3999) while it still holds the old session; then it accepts.
  REQUIRE(link.wait_ready(5s));
  CHECK(link.reconnections() == 1);
  CHECK(fake.stats().handshakes == 2);
  CHECK(fake.stats().sessions_ended == 1);
}

TEST_CASE("close() during a reconnection returns promptly", "[bebop][link][reconnect]") {
  auto fake = std::make_unique<FakeBebop>(fake_options());
  fake->start();
  BebopConfig c = quick_reconnect(*fake);
  c.handshake_timeout_ms = 5000;
  BebopLink link(c);
  link.connect();
  REQUIRE(link.wait_ready(3s));
  fake.reset();
  REQUIRE(eventually([&] { return link.link_state() == LinkState::reconnecting; }, 3s));
  const auto start = std::chrono::steady_clock::now();
  link.close();
  CHECK(std::chrono::steady_clock::now() - start < 1s);
}

TEST_CASE("after a reconnection the video flows again, its first picture whole from the new drone's next refresh",
          "[bebop][link][reconnect][video]") {
  FakeBebopOptions o = video_options(15);  // a refresh wave every second
  o.video_skip_frames = 15 + 3;            // each session joins three pictures into a wave
  auto first = std::make_unique<FakeBebop>(o);
  first->start();
  FakeBebopOptions again = same_ports(*first);
  again.video = true;
  again.video_fps = o.video_fps;
  again.video_skip_frames = o.video_skip_frames;
  // It starts at the route's other end, facing back: a picture drawn on the first drone's
  // pictures (the decoder's old references) would not look like its view.
  std::reverse(again.world.teach.path.begin(), again.world.teach.path.end());
  BebopConfig c = quick_reconnect(*first);
  c.video = true;
  BebopLink link(c);
  link.connect();
  REQUIRE(eventually([&] { return link.frames_decoded() >= 3; }, 5s));

  first.reset();
  REQUIRE(eventually([&] { return link.link_state() == LinkState::reconnecting; }, 3s));
  link.next_frame(0ms);  // the first drone's last picture
  FakeBebop second(again);
  second.start();
  REQUIRE(link.wait_ready(5s));
  const auto frame = next_picture(link, 5s);
  REQUIRE(frame);
  CHECK(second.stats().video_frames_sent >= 30 - 18 + 1);  // from the wave at picture 30
  CHECK(difference_from_view(again, second, frame->image) < 12);
  CHECK(eventually([&] { return second.stats().receiver_reports >= 1; }, 3s));  // reports follow
}
