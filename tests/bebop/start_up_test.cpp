// The driver's start-up and the details of the link that Parrot's libraries define: the order
// AllSettings -> AllStates -> ready, unknown telemetry until then, the camera command the drone
// reads, QoS in the handshake, pings and unknown frames as libARNetwork handles them.
#include <catch2/catch.hpp>

#include <boost/asio.hpp>

#include "loopback.hpp"
#include "semvtr/drone/bebop/messages.hpp"

using namespace semvtr;
using namespace semvtr::bebop;
using namespace semvtr::bebop::testing;
using namespace std::chrono_literals;

namespace {

namespace asio = boost::asio;
using asio::ip::tcp;
using asio::ip::udp;

// A drone made by hand on 127.0.0.1: accepts one handshake, then sends the datagrams a test
// gives it and collects the frames the controller sends. Nothing of FakeBebop or NetworkEndpoint.
class ScriptedDrone {
 public:
  ScriptedDrone() {
    acceptor_.async_accept(peer_, [this](boost::system::error_code ec) {
      if (!ec) read_request();
    });
    thread_ = std::thread([this] { io_.run(); });
  }
  ~ScriptedDrone() {
    io_.stop();
    thread_.join();
  }
  int port() const { return acceptor_.local_endpoint().port(); }

  void send(const Bytes& datagram) {
    REQUIRE(eventually([&] { return controller_port_ != 0; }, 2s));
    udp_.send_to(asio::buffer(datagram),
                 udp::endpoint(loopback(), static_cast<unsigned short>(controller_port_.load())));
  }
  // Every frame the controller sent within `wait`.
  std::vector<NetFrame> frames_for(std::chrono::milliseconds wait) {
    std::vector<NetFrame> out;
    const auto until = std::chrono::steady_clock::now() + wait;
    std::array<std::uint8_t, 65536> rx{};
    while (std::chrono::steady_clock::now() < until) {
      std::lock_guard lock(udp_mu_);
      boost::system::error_code ec;
      const std::size_t n = udp_.available(ec) ? udp_.receive(asio::buffer(rx), 0, ec) : 0;
      if (n == 0) {
        std::this_thread::sleep_for(2ms);
        continue;
      }
      for (auto& f : decode_datagram(std::span(rx.data(), n)).frames) out.push_back(std::move(f));
    }
    return out;
  }

 private:
  static asio::ip::address loopback() { return asio::ip::make_address("127.0.0.1"); }
  void read_request() {
    peer_.async_read_some(asio::buffer(chunk_), [this](boost::system::error_code ec, std::size_t n) {
      request_.append(chunk_.data(), n);
      try {
        const HandshakeRequest r = decode_request(request_);
        HandshakeReply reply;
        reply.c2d_port = udp_.local_endpoint().port();
        reply_ = encode_reply(reply);
        asio::write(peer_, asio::buffer(reply_));
        controller_port_ = r.d2c_port;
      } catch (const BebopError&) {
        if (!ec) read_request();
      }
    });
  }

  asio::io_context io_;
  tcp::acceptor acceptor_{io_, {loopback(), 0}};
  tcp::socket peer_{io_};
  udp::socket udp_{io_, {loopback(), 0}};
  std::mutex udp_mu_;
  std::array<char, 512> chunk_{};
  std::string request_, reply_;
  std::atomic<int> controller_port_{0};
  std::thread thread_;
};

BebopConfig scripted_config(const ScriptedDrone& drone) {
  BebopConfig c;
  c.address = "127.0.0.1";
  c.discovery_port = drone.port();
  c.d2c_port = 0;
  c.video = false;
  c.handshake_timeout_ms = 2000;
  return c;
}

Bytes frame(DataType type, std::uint8_t buffer, std::uint8_t seq, const Bytes& payload) {
  return encode_frame({type, buffer, seq, payload});
}

}  // namespace

TEST_CASE("AllStates waits for AllSettingsChanged and the link is ready only on AllStatesChanged",
          "[bebop][link][startup]") {
  FakeBebopOptions o = fake_options();
  o.start_up_reply_ms = 400;       // a drone slow to answer AllSettings and AllStates
  o.navdata_interval_ms = 60'000;  // no periodic battery: only AllStates tells it
  FakeBebop fake(o);
  fake.start();
  fake.set_battery(73);
  BebopLink link(link_config(fake));
  link.connect();
  // Until the drone has said: unknown, not 100 % and landed.
  const Telemetry early = link.telemetry();
  CHECK(link.link_state() == LinkState::connecting);
  CHECK_FALSE(early.battery_percent.has_value());
  CHECK(early.flying_state == FlyingState::unknown);
  CHECK(early.link_ok());  // connecting is not lost
  CHECK_FALSE(link.wait_ready(250ms));
  REQUIRE(link.wait_ready(3s));
  const FakeBebopStats s = fake.stats();
  CHECK(s.all_settings == 1);
  CHECK(s.all_states == 1);
  CHECK(s.all_states_early == 0);  // asked only once AllSettingsChanged had been sent
  const Telemetry t = link.telemetry();
  CHECK(t.battery_percent == 73.0);
  CHECK(t.flying_state == FlyingState::landed);
  CHECK(t.link == LinkState::connected);
  // Our limits follow the drone's state report.
  CHECK(eventually([&] { return fake.stats().max_tilt_deg.has_value(); }, 2s));
}

TEST_CASE("OrientationV2 goes out only to a drone that reported defaultCameraOrientationV2", "[bebop][link][camera]") {
  for (const bool v2 : {true, false}) {
    DYNAMIC_SECTION((v2 ? "a drone that reads V2" : "a drone that reads only V1")) {
      FakeBebopOptions o = fake_options();
      o.camera_orientation_v2 = v2;
      FakeBebop fake(o);
      fake.start();
      BebopConfig c = link_config(fake);
      c.camera_tilt_deg = -30;
      BebopLink link(c);
      link.connect();
      REQUIRE(link.wait_ready(3s));
      CHECK(link.state().camera_orientation_v2 == v2);
      REQUIRE(eventually([&] { return fake.stats().camera_tilt_deg == -30.0f; }, 2s));
      // Each orientation is repeated for 10 PCMD cycles: 10 at start-up, 10 after the change.
      const auto sent = [&] {
        const FakeBebopStats now = fake.stats();
        return v2 ? now.camera_v2_commands : now.camera_v1_commands;
      };
      REQUIRE(eventually([&] { return sent() == 10; }, 2s));
      link.set_camera_orientation(-12.4, 5);
      REQUIRE(eventually([&] { return fake.stats().camera_pan_deg == 5.0f; }, 2s));
      const FakeBebopStats s = fake.stats();
      // V1 carries whole degrees: -12.4 goes as -12.
      CHECK(*s.camera_tilt_deg == Approx(v2 ? -12.4 : -12.0));
      CHECK(eventually([&] { return sent() == 20; }, 2s));
      std::this_thread::sleep_for(100ms);
      CHECK(sent() == 20);  // and no more
      CHECK((v2 ? fake.stats().camera_v1_commands : fake.stats().camera_v2_commands) == 0);
    }
  }
}

TEST_CASE("the handshake asks for QoS as libARDiscovery does", "[bebop][link][handshake]") {
  FakeBebop fake(fake_options());
  fake.start();
  BebopLink link(link_config(fake));
  link.connect();
  CHECK(fake.stats().qos_mode_requested == 1);
}

TEST_CASE("the driver answers every ping from the drone, one repeating a sequence number too",
          "[bebop][link][sequence]") {
  ScriptedDrone drone;
  BebopLink link(scripted_config(drone));
  link.connect();
  const Bytes first{1, 0, 0, 0, 2, 0, 0, 0}, second{1, 0, 0, 0, 3, 0, 0, 0};
  drone.send(frame(DataType::data, buffer_id::ping, 5, first));
  drone.send(frame(DataType::data, buffer_id::ping, 5, second));  // the same seq again
  std::vector<Bytes> pongs;
  for (const auto& f : drone.frames_for(500ms))
    if (f.buffer == buffer_id::pong) pongs.push_back(f.payload);
  REQUIRE(pongs.size() == 2);
  CHECK(pongs[0] == first);
  CHECK(pongs[1] == second);
}

TEST_CASE("the driver reads the events after a frame of unknown type in the same datagram", "[bebop][link][decoding]") {
  ScriptedDrone drone;
  BebopLink link(scripted_config(drone));
  link.connect();
  Bytes datagram = frame(static_cast<DataType>(9), buffer_id::d2c_navdata, 1, msg::battery_state_changed(11));
  const Bytes battery = frame(DataType::data, buffer_id::d2c_navdata, 2, msg::battery_state_changed(42));
  datagram.insert(datagram.end(), battery.begin(), battery.end());
  drone.send(datagram);
  CHECK(eventually([&] { return link.telemetry().battery_percent == 42.0; }, 2s));
  // The link publishes its network counters on its 10 ms tick, not with each datagram.
  CHECK(eventually([&] { return link.network_stats().unknown_type_frames == 1; }, 1s));
}
