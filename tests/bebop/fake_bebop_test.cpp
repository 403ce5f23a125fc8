// The fake Bebop as a client that is not ours sees it: a controller written from the fact sheet
// (a TCP handshake, one UDP socket, frames built by hand), nothing of BebopLink. Where the fake
// once answered unlike the drone, the case says so (docs/bebop.md, "How the fake differs").
#include <catch2/catch.hpp>

#include <poll.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <thread>

#include <boost/asio.hpp>

#include "loopback.hpp"
#include "semvtr/drone/bebop/command.hpp"
#include "semvtr/drone/bebop/frame.hpp"
#include "semvtr/drone/bebop/handshake.hpp"
#include "semvtr/drone/bebop/messages.hpp"

using namespace semvtr;
using namespace semvtr::bebop;
using namespace semvtr::bebop::testing;
using namespace std::chrono_literals;
namespace asio = boost::asio;
using asio::ip::tcp;
using asio::ip::udp;

namespace {

const auto kLoopback = asio::ip::make_address("127.0.0.1");

class RawController {
 public:
  // Shakes hands with `fake` (with video ports when `video`) and listens on a free UDP port.
  explicit RawController(const FakeBebop& fake, bool video = false) {
    d2c_.open(udp::v4());
    d2c_.bind({kLoopback, 0});
    HandshakeRequest request;
    request.d2c_port = d2c_.local_endpoint().port();
    if (video) {
      request.video_stream_port = 55004;  // never opened: the test reads the reply only
      request.video_control_port = 55005;
    }
    tcp::socket s(io_);
    s.connect({kLoopback, static_cast<unsigned short>(fake.port())});
    asio::write(s, asio::buffer(encode_request(request)));
    std::string text;
    boost::system::error_code ec;
    std::array<char, 512> chunk{};
    while (!ec) text.append(chunk.data(), s.read_some(asio::buffer(chunk), ec));
    reply = decode_reply(text);
  }

  void send(DataType type, std::uint8_t buffer, Bytes payload) {
    const Bytes d = encode_frame({type, buffer, ++seq_[buffer], std::move(payload)});
    d2c_.send_to(asio::buffer(d), udp::endpoint(kLoopback, static_cast<unsigned short>(reply.c2d_port)));
  }

  // The first frame from the drone that `match` accepts within `timeout`; acks every acked event
  // on the way, as any controller must.
  std::optional<NetFrame> wait_for(const std::function<bool(const NetFrame&)>& match,
                                   std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      pollfd p{d2c_.native_handle(), POLLIN, 0};
      if (left.count() <= 0 || ::poll(&p, 1, static_cast<int>(left.count())) <= 0) return std::nullopt;
      std::array<std::uint8_t, 65536> rx{};
      udp::endpoint from;
      const std::size_t n = d2c_.receive_from(asio::buffer(rx), from);
      for (NetFrame& f : decode_datagram(std::span(rx.data(), n)).frames) {
        if (f.type == DataType::data_with_ack) send(DataType::ack, buffer_id::ack_of(f.buffer), Bytes{f.seq});
        if (match(f)) return std::move(f);
      }
    }
  }

  // The command ids of the acked events received until `last` (included) or `timeout`.
  std::vector<CommandId> events_until(CommandId last, std::chrono::milliseconds timeout) {
    std::vector<CommandId> ids;
    wait_for(
        [&](const NetFrame& f) {
          const auto r = CommandReader::open(f.payload);
          if (f.buffer != buffer_id::d2c_event || !r) return false;
          ids.push_back(r->id());
          return r->id() == last;
        },
        timeout);
    return ids;
  }

  HandshakeReply reply;

 private:
  asio::io_context io_;
  udp::socket d2c_{io_};
  std::map<std::uint8_t, std::uint8_t> seq_;
};

std::function<bool(const NetFrame&)> event_is(CommandId id) {
  return [id](const NetFrame& f) {
    const auto r = CommandReader::open(f.payload);
    return f.buffer == buffer_id::d2c_event && r && r->id() == id;
  };
}

std::function<bool(const NetFrame&)> ack_of(std::uint8_t buffer) {
  return [buffer](const NetFrame& f) { return f.type == DataType::ack && f.buffer == buffer_id::ack_of(buffer); };
}

// A UDP port free a moment ago (the fake binds it right after).
int free_udp_port() {
  asio::io_context io;
  udp::socket s(io, udp::endpoint(kLoopback, 0));
  return s.local_endpoint().port();
}

}  // namespace

// node-bebop sends to 54321 whatever the reply says; the fake once listened on a random port.
TEST_CASE("the fake's options default to the drone's own ports", "[bebop][fake]") {
  const FakeBebopOptions o;
  CHECK(o.port == 44444);
  CHECK(o.c2d_port == 54321);
  CHECK(o.video_stream_port == 5004);
  CHECK(o.video_control_port == 5005);
}

TEST_CASE("the reply names the ports the fake was told to take, and frames sent there arrive", "[bebop][fake]") {
  FakeBebopOptions o = fake_options();
  o.video = true;
  o.c2d_port = free_udp_port();
  o.video_stream_port = free_udp_port();
  o.video_control_port = free_udp_port();
  FakeBebop fake(o);
  fake.start();
  CHECK(fake.c2d_port() == o.c2d_port);
  RawController c(fake, /*video=*/true);
  CHECK(c.reply.status == 0);
  CHECK(c.reply.c2d_port == o.c2d_port);
  CHECK(c.reply.video_server_stream_port == o.video_stream_port);
  CHECK(c.reply.video_server_control_port == o.video_control_port);
  c.send(DataType::data_with_ack, buffer_id::c2d_ack, msg::flat_trim());
  CHECK(c.wait_for(ack_of(buffer_id::c2d_ack), 1s));
  CHECK(fake.stats().flat_trims == 1);
}

TEST_CASE("a fake told to take a port that is in use says which one", "[bebop][fake]") {
  asio::io_context io;
  udp::socket taken(io, udp::endpoint(kLoopback, 0));
  FakeBebopOptions o = fake_options();
  o.c2d_port = taken.local_endpoint().port();
  FakeBebop fake(o);
  CHECK_THROWS_WITH(fake.start(), Catch::Contains(std::to_string(o.c2d_port)) && Catch::Contains("UDP c2d"));
}

// The fake once acked and applied a command on any buffer (the drone reads 10, 11 and 12 only).
TEST_CASE("the fake ignores a command on a buffer the drone does not read", "[bebop][fake]") {
  FakeBebop fake(fake_options());
  fake.start();
  RawController c(fake);
  c.send(DataType::data_with_ack, 13, msg::take_off());
  CHECK_FALSE(c.wait_for(ack_of(13), 400ms));
  CHECK(fake.stats().takeoffs == 0);
  CHECK(fake.stats().foreign_frames == 1);
  // node-bebop sends TakeOff unacked on the PCMD buffer: the drone reads that one.
  c.send(DataType::data, buffer_id::c2d_non_ack, msg::take_off());
  CHECK(eventually([&] { return fake.stats().takeoffs == 1; }, 1s));
}

// The fake once left VideoStreamMode (which our driver sends on connect) unanswered.
TEST_CASE("VideoStreamMode is answered with VideoStreamModeChanged", "[bebop][fake]") {
  FakeBebop fake(fake_options());
  fake.start();
  RawController c(fake);
  c.send(DataType::data_with_ack, buffer_id::c2d_ack, msg::video_stream_mode(1));
  const auto changed = c.wait_for(event_is(ids::video_stream_mode_changed), 1s);
  REQUIRE(changed);
  auto r = CommandReader::open(changed->payload);
  CHECK(r->i32() == 1);
  CHECK(fake.stats().video_stream_mode == 1);
}

TEST_CASE("a command the drone does not know is acked and changes nothing", "[bebop][fake]") {
  FakeBebop fake(fake_options());
  fake.start();
  RawController c(fake);
  c.send(DataType::data_with_ack, buffer_id::c2d_ack, CommandWriter({1, 0, 5}).u8(1).take());  // NavigateHome
  CHECK(c.wait_for(ack_of(buffer_id::c2d_ack), 1s));
  c.send(DataType::data_with_ack, buffer_id::c2d_ack, CommandWriter({1, 200, 7}).take());  // no such class
  CHECK(c.wait_for(ack_of(buffer_id::c2d_ack), 1s));
  CHECK(fake.flying_state() == FlyingState::landed);
  c.send(DataType::data_with_ack, buffer_id::c2d_ack, msg::all_states());  // still answering
  CHECK(c.wait_for(event_is(ids::all_states_changed), 2s));
}

// libARController waits for the end markers without a timeout; they must close each burst.
TEST_CASE("AllSettings and AllStates are answered with their events, the end marker last", "[bebop][fake]") {
  FakeBebop fake(fake_options());
  fake.start();
  RawController c(fake);
  c.send(DataType::data_with_ack, buffer_id::c2d_ack, msg::all_settings());
  std::vector<CommandId> settings = c.events_until(ids::all_settings_changed, 2s);
  REQUIRE_FALSE(settings.empty());
  CHECK(settings.back() == ids::all_settings_changed);
  CHECK(std::count(settings.begin(), settings.end(), ids::max_tilt_changed) == 1);
  c.send(DataType::data_with_ack, buffer_id::c2d_ack, msg::all_states());
  std::vector<CommandId> states = c.events_until(ids::all_states_changed, 2s);
  REQUIRE_FALSE(states.empty());
  CHECK(states.back() == ids::all_states_changed);
  CHECK(std::count(states.begin(), states.end(), ids::flying_state_changed) == 1);
  CHECK(std::count(states.begin(), states.end(), ids::alert_state_changed) == 1);
}

// The fake once answered AllStates with the alert of its last simulator step, "none" right
// after connecting at 15 %; the drone's states are the current ones.
TEST_CASE("AllStates reports a low battery's alert at once", "[bebop][fake]") {
  FakeBebopOptions o = fake_options();
  o.step_interval_ms = 60'000;  // no simulator step during the test: only AllStates can tell
  FakeBebop fake(o);
  fake.set_battery(15);
  fake.start();
  RawController c(fake);
  c.send(DataType::data_with_ack, buffer_id::c2d_ack, msg::all_states());
  const auto alert = c.wait_for(event_is(ids::alert_state_changed), 2s);
  REQUIRE(alert);
  CHECK(CommandReader::open(alert->payload)->i32() == static_cast<std::int32_t>(AlertCode::low_battery));
}

// Parrot: the drone keeps the last PCMD "a very short period", then hovers; so must the fake,
// with no zero PCMD from the controller.
TEST_CASE("when PCMDs stop arriving the fake hovers in place", "[bebop][fake]") {
  FakeBebop fake(fake_options());
  fake.start();
  RawController c(fake);
  c.send(DataType::data_with_ack, buffer_id::c2d_ack, msg::take_off());
  REQUIRE(eventually([&] { return fake.flying_state() == FlyingState::hovering; }, 5s));
  for (int i = 0; i < 8; ++i) {  // 200 ms of forward at 40 Hz, then nothing
    c.send(DataType::data, buffer_id::c2d_non_ack, msg::pcmd({1, 0, 50, 0, 0, 0}));
    std::this_thread::sleep_for(25ms);
  }
  CHECK(fake.flying_state() == FlyingState::flying);
  REQUIRE(eventually([&] { return fake.flying_state() == FlyingState::hovering; }, 2s));
  const Pose a = fake.pose();
  std::this_thread::sleep_for(300ms);
  const Pose b = fake.pose();
  CHECK(std::hypot(b.x - a.x, b.y - a.y) < 0.05 * 0.3 + 1e-3);  // below the 0.05 m/s of hovering
  CHECK(b.z == Approx(1.0).margin(0.05));
}
