// The driver against the fake Bebop on loopback: handshake, acks under loss, keep-alive,
// failsafes, flight.
#include <catch2/catch.hpp>

#include <algorithm>
#include <boost/asio.hpp>
#include <nlohmann/json.hpp>

#include "loopback.hpp"

using namespace semvtr;
using namespace semvtr::bebop;
using namespace semvtr::bebop::testing;
using namespace std::chrono_literals;

namespace {

bool has_alert(const Telemetry& t, const std::string& a) {
  return std::find(t.alerts.begin(), t.alerts.end(), a) != t.alerts.end();
}

FakeBebop& started(FakeBebop& fake) {
  fake.start();
  return fake;
}

// A fake Bebop and a link to it that has connected and heard the answers to its start-up sequence.
struct ReadyLink {
  explicit ReadyLink(FakeBebopOptions options = fake_options())
      : fake(std::move(options)), link(link_config(started(fake))) {
    link.connect();
    REQUIRE(link.wait_ready(3s));
  }
  FakeBebop fake;
  BebopLink link;
};

}  // namespace

TEST_CASE("the handshake succeeds and the start-up sequence reaches the drone", "[bebop][link]") {
  FakeBebop fake(fake_options());
  fake.start();
  BebopConfig config = link_config(fake);
  config.max_tilt_deg = 12;
  config.max_vertical_speed_mps = 0.8;
  config.max_rotation_speed_dps = 60;
  BebopLink link(config);
  link.connect();
  REQUIRE(link.wait_ready(3s));
  REQUIRE(eventually([&] { return fake.stats().max_rotation_speed_dps.has_value(); }, 2s));
  const FakeBebopStats s = fake.stats();
  CHECK(s.handshakes == 1);
  CHECK(s.all_settings == 1);
  CHECK(s.all_states == 1);
  CHECK(s.current_date.size() == 10);  // 2024-05-01
  CHECK(s.current_time.front() == 'T');
  CHECK(*s.max_tilt_deg == Approx(12));
  CHECK(*s.max_vertical_speed_mps == Approx(0.8));
  CHECK(*s.max_rotation_speed_dps == Approx(60));
  const DroneState d = link.state();
  REQUIRE(d.max_tilt_deg.has_value());
  CHECK(d.max_tilt_deg->max == Approx(30));
  CHECK(d.software_version == "4.7.1-fake");
  CHECK(link.describe() == "Bebop 2 at 127.0.0.1");
}

TEST_CASE("a refused handshake is reported with the drone's reason", "[bebop][link]") {
  FakeBebopOptions o = fake_options();
  o.refuse_status = -3999;
  FakeBebop fake(o);
  fake.start();
  BebopLink link(link_config(fake));
  try {
    link.connect();
    FAIL("connect() accepted a refusal");
  } catch (const BebopError& e) {
    CHECK_THAT(e.what(), Catch::Contains("refused") && Catch::Contains("another controller"));
  }
  CHECK(fake.stats().refusals == 1);
}

TEST_CASE("a second controller is refused while one is connected", "[bebop][link]") {
  FakeBebop fake(fake_options());
  fake.start();
  BebopLink first(link_config(fake));
  first.connect();
  BebopLink second(link_config(fake));
  CHECK_THROWS_WITH(second.connect(), Catch::Contains("-3999"));
}

TEST_CASE("an unreachable drone is reported as such", "[bebop][link]") {
  int port = 0;
  {
    FakeBebop gone(fake_options());
    gone.start();
    port = gone.port();
  }
  BebopConfig c;
  c.address = "127.0.0.1";
  c.discovery_port = port;
  c.d2c_port = 0;
  c.video = false;
  BebopLink link(c);
  CHECK_THROWS_WITH(link.connect(), Catch::Contains("cannot reach the Bebop at 127.0.0.1"));
}

TEST_CASE("commands get through 20% loss each way, retransmitted and delivered once", "[bebop][link]") {
  FakeBebopOptions o = fake_options();
  o.drop_share = 0.2;
  FakeBebop fake(o);
  fake.start();
  BebopLink link(link_config(fake));
  link.connect();
  REQUIRE(link.wait_ready(10s));  // AllSettings/AllStates retry until answered
  link.takeoff();
  for (int i = 0; i < 10; ++i) link.set_max_tilt(5 + i);
  REQUIRE(eventually([&] { return fake.stats().max_tilt_deg == 14.0f; }, 10s));
  const FakeBebopStats s = fake.stats();
  CHECK(s.takeoffs == 1);  // retransmissions of it were recognised as duplicates
  CHECK(link.network_stats().retransmissions > 0);
  CHECK(s.datagrams_dropped > 0);
  CHECK(eventually([&] { return link.state().max_tilt_deg && link.state().max_tilt_deg->current == 14.0f; }, 5s));
}

TEST_CASE("pings are answered with pongs both ways", "[bebop][link]") {
  FakeBebop fake(fake_options());
  fake.start();
  BebopLink link(link_config(fake));
  link.connect();
  CHECK(eventually([&] { return fake.stats().pongs_received >= 2; }, 3s));
  CHECK(eventually([&] { return link.network_stats().pongs_received >= 2; }, 3s));
  CHECK(link.network_stats().pings_received >= 2);
  CHECK(link.network_stats().last_round_trip.has_value());
}

TEST_CASE("a silent drone makes link_ok false within the configured time", "[bebop][link][failsafe]") {
  FakeBebop fake(fake_options());
  fake.start();
  BebopConfig c = link_config(fake);
  c.link_timeout_ms = 400;
  BebopLink link(c);
  link.connect();
  REQUIRE(link.wait_ready(3s));
  CHECK(link.telemetry().link_ok());
  fake.set_silent(true);
  const auto silent_at = std::chrono::steady_clock::now();
  REQUIRE(eventually([&] { return !link.telemetry().link_ok(); }, 2s));
  const auto after = std::chrono::steady_clock::now() - silent_at;
  CHECK(after >= 350ms);          // not before the timeout (less one tick)
  CHECK(after <= 400ms + 300ms);  // and soon after it
  CHECK(link.link_lost());
  CHECK(has_alert(link.telemetry(), "link_lost"));
  fake.set_silent(false);
  CHECK(eventually([&] { return link.telemetry().link_ok(); }, 2s));
  CHECK(link.link_lost());  // latched for the mission
}

TEST_CASE("take-off produces flying-state events that reach the telemetry", "[bebop][link][flight]") {
  FakeBebop fake(fake_options());
  fake.start();
  BebopConfig config = link_config(fake);
  config.speed_loop.enabled = false;  // the open loop's PCMD (the loop's: speed_loop_link_test.cpp)
  BebopLink link(config);
  link.connect();
  REQUIRE(link.wait_ready(3s));
  CHECK(link.telemetry().flying_state == FlyingState::landed);
  link.takeoff();
  CHECK(eventually([&] { return link.telemetry().flying_state == FlyingState::takingoff; }, 2s));
  REQUIRE(eventually([&] { return link.telemetry().flying_state == FlyingState::hovering; }, 6s));
  CHECK(eventually([&] { return std::abs(link.telemetry().altitude_m - fake.pose().z) < 0.05; }, 2s));
  CHECK(link.telemetry().altitude_m == Approx(1.0).margin(0.1));

  const Pose start = fake.pose();
  for (int i = 0; i < 40; ++i) {  // 1 s of forward flight, commands refreshed like a mission
    link.command({0.5, 0, 0, 0});
    std::this_thread::sleep_for(25ms);
  }
  const Pose moved = fake.pose();
  const double along = (moved.x - start.x) * std::cos(start.yaw) + (moved.y - start.y) * std::sin(start.yaw);
  // 0.5 m/s is the tilt atan(0.5 * 0.35 / 9.81) = 1.02 deg = pitch 10 % of 10 deg, whose terminal
  // speed 9.81 tan(1 deg) / 0.35 = 0.489 m/s is approached with 1 / 0.35 s: in 1 s the airframe
  // covers 0.489 (1 - (1 - e^-0.35) / 0.35) = 0.077 m (a steady 0.5 m/s would be 0.5 m).
  CHECK(along > 0.077 - 0.03);
  CHECK(along < 0.077 + 0.08);  // a slow loop flies a little longer
  CHECK(fake.stats().last_pcmd->pitch == 10);

  link.land();
  CHECK(eventually([&] { return link.telemetry().flying_state == FlyingState::landed; }, 6s));
}

TEST_CASE("a stale command is replaced by hover", "[bebop][link][failsafe]") {
  FakeBebop fake(fake_options());
  fake.start();
  BebopConfig c = link_config(fake);
  c.command_fresh_ms = 200;
  BebopLink link(c);
  link.connect();
  link.command({0.3, 0, 0, 0});  // 0.3 m/s: atan(0.3 * 0.35 / 9.81) = 0.61 deg, pitch 6 % of 10 deg
  REQUIRE(eventually(
      [&] {
        auto p = fake.stats().last_pcmd;
        return p && p->pitch == 6;
      },
      1s));
  CHECK(eventually(
      [&] {
        auto p = fake.stats().last_pcmd;
        return p && *p == Pcmd{};
      },
      1s));
  CHECK(fake.stats().pcmds > 5);  // sent on the timer, not only when commanded
}

TEST_CASE_METHOD(ReadyLink, "emergency gets through heavy loss", "[bebop][link][failsafe]") {
  link.takeoff();
  REQUIRE(eventually([&] { return fake.flying_state() == FlyingState::hovering; }, 6s));
  fake.set_drop_share(0.6);
  link.emergency();
  CHECK(eventually([&] { return fake.flying_state() == FlyingState::emergency; }, 5s));
  CHECK(fake.stats().emergencies == 1);
}

TEST_CASE_METHOD(ReadyLink, "a low battery raises the low_battery alert", "[bebop][link][failsafe]") {
  CHECK_FALSE(has_alert(link.telemetry(), "low_battery"));
  fake.set_battery(15);
  REQUIRE(eventually([&] { return has_alert(link.telemetry(), "low_battery"); }, 2s));
  CHECK(link.state().alert == AlertCode::low_battery);
  CHECK(eventually([&] { return link.telemetry().battery_percent == 15; }, 2s));
}

TEST_CASE("the battery drains while airborne, not on the ground, and reaches low_battery", "[bebop][link][failsafe]") {
  // 100 % in 60 s of flight from 22.5 %: 1.667 %/s; the drone reports whole percent, 20 once the
  // level is 20.5, after 1.2 s airborne (take-off included), and that reading raises low_battery.
  FakeBebopOptions o = fake_options();
  o.battery_life_s = 60;
  o.battery_start_percent = 22.5;
  ReadyLink ready(o);
  BebopLink& link = ready.link;
  std::this_thread::sleep_for(1500ms);            // landed: no drain
  CHECK(link.telemetry().battery_percent == 23);  // 22.5 rounded
  const auto took_off = std::chrono::steady_clock::now();
  link.takeoff();
  REQUIRE(eventually([&] { return has_alert(link.telemetry(), "low_battery"); }, 5s));
  const std::chrono::duration<double> after = std::chrono::steady_clock::now() - took_off;
  CHECK(after.count() > 1.2 - 0.05);
  CHECK(after.count() < 1.2 + 1.0);  // the 5 Hz navdata and a loaded machine
  CHECK(link.telemetry().battery_percent.value_or(100) <= 20);
  CHECK(link.telemetry().battery_percent.value_or(0) > 10);
}

TEST_CASE_METHOD(ReadyLink, "a drone alert such as cut_out is surfaced by name", "[bebop][link][failsafe]") {
  fake.raise_alert(AlertCode::cut_out);
  CHECK(eventually([&] { return has_alert(link.telemetry(), "cut_out"); }, 2s));
}

TEST_CASE("the configuration reads from JSON and names bad keys", "[bebop][config]") {
  const BebopConfig c = bebop_config_from_json(nlohmann::json{{"link_timeout_ms", 1500}, {"video", false}});
  CHECK(c.link_timeout_ms == 1500);
  CHECK_FALSE(c.video);
  CHECK(c.address == "192.168.42.1");
  CHECK(bebop_config_from_json(to_json(c)).link_timeout_ms == 1500);
  CHECK_THROWS_WITH(bebop_config_from_json(nlohmann::json{{"link_timeout", 1}}),
                    Catch::Contains("bebop.link_timeout") && Catch::Contains("unknown key"));
  CHECK_THROWS_WITH(bebop_config_from_json(nlohmann::json{{"max_tilt_deg", "ten"}}),
                    Catch::Contains("bebop.max_tilt_deg"));
  CHECK_THROWS_WITH(bebop_config_from_json(nlohmann::json{{"max_tilt_deg", 90}}), Catch::Contains("0..35"));
}

TEST_CASE("duplicated and reordered datagrams still deliver each command and event once", "[bebop][link]") {
  FakeBebopOptions o = fake_options();
  o.duplicate_share = 0.3;
  o.reorder_share = 0.3;
  ReadyLink ready(o);
  FakeBebop& fake = ready.fake;
  BebopLink& link = ready.link;
  link.takeoff();
  REQUIRE(eventually([&] { return link.telemetry().flying_state == FlyingState::hovering; }, 6s));
  CHECK(fake.stats().takeoffs == 1);
  CHECK(link.network_stats().duplicates_dropped > 0);
  link.land();
  CHECK(eventually([&] { return link.telemetry().flying_state == FlyingState::landed; }, 6s));
}

TEST_CASE("a command before connect() is dropped, not sent later", "[bebop][link]") {
  FakeBebop fake(fake_options());
  fake.start();
  BebopLink link(link_config(fake));
  link.takeoff();
  link.connect();
  REQUIRE(link.wait_ready(3s));
  std::this_thread::sleep_for(300ms);
  CHECK(fake.stats().takeoffs == 0);
  link.close();
  CHECK_THROWS_WITH(link.connect(), Catch::Contains("closed"));
}

TEST_CASE("the fake ends a silent session and then accepts a new controller", "[bebop][link]") {
  FakeBebopOptions o = fake_options();
  o.session_timeout_ms = 300;
  FakeBebop fake(o);
  fake.start();
  {
    BebopLink first(link_config(fake));
    first.connect();
    REQUIRE(first.wait_ready(3s));
  }  // closed: nothing more reaches the fake
  REQUIRE(eventually([&] { return fake.stats().sessions_ended == 1; }, 2s));
  BebopLink second(link_config(fake));
  second.connect();
  CHECK(second.wait_ready(3s));
  CHECK(fake.stats().handshakes == 2);
}

TEST_CASE("a drone that never answers the handshake times out with a clear message", "[bebop][link]") {
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor mute(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  boost::asio::ip::tcp::socket peer(io);
  mute.async_accept(peer, [](boost::system::error_code) {});
  std::thread server([&] { io.run(); });
  BebopConfig c;
  c.address = "127.0.0.1";
  c.discovery_port = mute.local_endpoint().port();
  c.d2c_port = 0;
  c.video = false;
  c.handshake_timeout_ms = 300;
  BebopLink link(c);
  CHECK_THROWS_WITH(link.connect(), Catch::Contains("did not answer the handshake in time"));
  server.join();
}
