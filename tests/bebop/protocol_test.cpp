// Frame and command encoding against the hand-computed bytes of the fact sheet (§16).
#include <catch2/catch.hpp>

#include <limits>

#include "semvtr/drone/bebop/airframe.hpp"
#include "semvtr/drone/bebop/events.hpp"
#include "semvtr/drone/bebop/frame.hpp"
#include "semvtr/drone/bebop/messages.hpp"
#include "semvtr/drone/bebop/network.hpp"

using namespace semvtr;
using namespace semvtr::bebop;

namespace {

Bytes frame(DataType type, std::uint8_t buffer, std::uint8_t seq, Bytes payload) {
  return encode_frame({type, buffer, seq, std::move(payload)});
}
Bytes acked(std::uint8_t seq, Bytes payload) {
  return frame(DataType::data_with_ack, buffer_id::c2d_ack, seq, std::move(payload));
}
Bytes cat(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

TEST_CASE("TakeOff is encoded as in the fact sheet", "[bebop][encoding]") {
  CHECK(acked(1, msg::take_off()) == Bytes{0x04, 0x0B, 0x01, 0x0B, 0, 0, 0, 0x01, 0x00, 0x01, 0x00});
}

TEST_CASE("the drone's ack of TakeOff is encoded as in the fact sheet", "[bebop][encoding]") {
  CHECK(frame(DataType::ack, buffer_id::ack_of(buffer_id::c2d_ack), 1, {1}) ==
        Bytes{0x01, 0x8B, 0x01, 0x08, 0, 0, 0, 0x01});
}

TEST_CASE("PCMD is encoded as in the fact sheet", "[bebop][encoding]") {
  Pcmd p{1, 0, 50, -20, 10, 0};
  CHECK(frame(DataType::data, buffer_id::c2d_non_ack, 5, msg::pcmd(p)) ==
        Bytes{0x02, 0x0A, 0x05, 0x14, 0, 0, 0, 0x01, 0x00, 0x02, 0x00, 0x01, 0x00, 0x32, 0xEC, 0x0A, 0, 0, 0, 0});
  p.timestamp_and_seq = (7u << 24) | 123456u;
  CHECK(frame(DataType::data, buffer_id::c2d_non_ack, 6, msg::pcmd(p)) ==
        Bytes{0x02, 0x0A, 0x06, 0x14, 0,    0,    0,    0x01, 0x00, 0x02,
              0x00, 0x01, 0x00, 0x32, 0xEC, 0x0A, 0x40, 0xE2, 0x01, 0x07});
}

TEST_CASE("a hover command is the all-zero PCMD", "[bebop][encoding]") {
  CHECK(frame(DataType::data, buffer_id::c2d_non_ack, 7, msg::pcmd(to_pcmd(VelocityCommand::hover()))) ==
        Bytes{0x02, 0x0A, 0x07, 0x14, 0, 0, 0, 0x01, 0x00, 0x02, 0x00, 0, 0, 0, 0, 0, 0, 0, 0, 0});
}

TEST_CASE("emergency and the other commands are encoded as in the fact sheet", "[bebop][encoding]") {
  CHECK(frame(DataType::data_with_ack, buffer_id::c2d_emergency, 1, msg::emergency()) ==
        Bytes{0x04, 0x0C, 0x01, 0x0B, 0, 0, 0, 0x01, 0x00, 0x04, 0x00});
  CHECK(acked(3, msg::flat_trim()) == Bytes{0x04, 0x0B, 0x03, 0x0B, 0, 0, 0, 1, 0, 0, 0});
  CHECK(acked(4, msg::all_settings()) == Bytes{0x04, 0x0B, 0x04, 0x0B, 0, 0, 0, 0, 2, 0, 0});
  CHECK(acked(5, msg::all_states()) == Bytes{0x04, 0x0B, 0x05, 0x0B, 0, 0, 0, 0, 4, 0, 0});
  CHECK(acked(6, msg::video_enable(true)) == Bytes{0x04, 0x0B, 0x06, 0x0C, 0, 0, 0, 1, 0x15, 0, 0, 1});
  CHECK(acked(7, msg::video_stream_mode(0)) == Bytes{0x04, 0x0B, 0x07, 0x0F, 0, 0, 0, 1, 0x15, 1, 0, 0, 0, 0, 0});
  CHECK(acked(8, msg::current_date("2024-05-01")) == Bytes{0x04, 0x0B, 0x08, 0x16, 0,    0,    0,    0,
                                                           4,    1,    0,    0x32, 0x30, 0x32, 0x34, 0x2D,
                                                           0x30, 0x35, 0x2D, 0x30, 0x31, 0x00});
  CHECK(acked(9, msg::current_time("T143005+0200")).size() == 0x18);
  CHECK(acked(10, msg::max_tilt(10.0f)) == Bytes{0x04, 0x0B, 0x0A, 0x0F, 0, 0, 0, 1, 2, 1, 0, 0x00, 0x00, 0x20, 0x41});
  CHECK(acked(11, msg::max_vertical_speed(1.0f)) ==
        Bytes{0x04, 0x0B, 0x0B, 0x0F, 0, 0, 0, 1, 0x0B, 0, 0, 0x00, 0x00, 0x80, 0x3F});
  CHECK(acked(12, msg::max_rotation_speed(90.0f)) ==
        Bytes{0x04, 0x0B, 0x0C, 0x0F, 0, 0, 0, 1, 0x0B, 1, 0, 0x00, 0x00, 0xB4, 0x42});
  CHECK(frame(DataType::data, buffer_id::c2d_non_ack, 8, msg::camera_orientation_v2(-30, 0)) ==
        Bytes{0x02, 0x0A, 0x08, 0x13, 0, 0, 0, 1, 1, 1, 0, 0x00, 0x00, 0xF0, 0xC1, 0, 0, 0, 0});
  CHECK(frame(DataType::data, buffer_id::c2d_non_ack, 9, msg::camera_orientation(-30, 0)) ==
        Bytes{0x02, 0x0A, 0x09, 0x0D, 0, 0, 0, 1, 1, 0, 0, 0xE2, 0x00});
}

TEST_CASE("a datagram of two frames decodes into both", "[bebop][decoding]") {
  const Bytes battery{0x02, 0x7F, 0x09, 0x0C, 0, 0, 0, 0x00, 0x05, 0x01, 0x00, 0x57};
  const Bytes attitude{0x02, 0x7F, 0x0A, 0x17, 0,    0,    0,    0x01, 0x04, 0x06, 0x00, 0,
                       0,    0,    0,    0xCD, 0xCC, 0x4C, 0xBD, 0xF9, 0x0F, 0xC9, 0x3F};
  const DecodedDatagram d = decode_datagram(cat(attitude, battery));
  REQUIRE(d.error.empty());
  REQUIRE(d.frames.size() == 2);
  CHECK(d.frames[0].seq == 0x0A);
  CHECK(d.frames[1].buffer == buffer_id::d2c_navdata);

  DroneState s;
  CHECK(apply_event(d.frames[0].payload, s));
  CHECK(apply_event(d.frames[1].payload, s));
  CHECK(s.telemetry.battery_percent == 87);
  CHECK(s.telemetry.roll_rad == Approx(0.0));
  CHECK(s.telemetry.pitch_rad == Approx(-0.05));
  // Bebop yaw +pi/2 (clockwise from north: facing east) is semvtr yaw 0 (facing +x, east).
  CHECK(s.telemetry.yaw_rad == Approx(0.0).margin(1e-4));
}

TEST_CASE("FlyingStateChanged(hovering) decodes and is acked as in the fact sheet", "[bebop][decoding]") {
  const Bytes event{0x04, 0x7E, 0x2A, 0x0F, 0, 0, 0, 0x01, 0x04, 0x01, 0x00, 0x02, 0, 0, 0};
  NetworkEndpoint controller(controller_outputs(std::chrono::milliseconds(150), 5));
  const auto now = NetworkEndpoint::Clock::now();
  const auto frames = controller.receive(event, now);
  REQUIRE(frames.size() == 1);
  DroneState s;
  REQUIRE(apply_event(frames[0].payload, s));
  CHECK(s.flying_code == FlyingStateCode::hovering);
  CHECK(s.telemetry.flying_state == FlyingState::hovering);
  const auto out = controller.flush(now);
  REQUIRE(out.size() == 1);
  CHECK(out[0] == Bytes{0x01, 0xFE, 0x01, 0x08, 0, 0, 0, 0x2A});
}

TEST_CASE("a ping is answered by a pong with the same payload", "[bebop][decoding]") {
  const Bytes ping{0x02, 0x00, 0x03, 0x0F, 0, 0, 0, 0xD2, 0x04, 0, 0, 0x00, 0x65, 0xCD, 0x1D};
  NetworkEndpoint controller(controller_outputs(std::chrono::milliseconds(150), 5));
  const auto now = NetworkEndpoint::Clock::now();
  CHECK(controller.receive(ping, now).empty());
  const auto out = controller.flush(now);
  REQUIRE(out.size() == 1);
  CHECK(out[0] == Bytes{0x02, 0x01, 0x01, 0x0F, 0, 0, 0, 0xD2, 0x04, 0, 0, 0x00, 0x65, 0xCD, 0x1D});
}

TEST_CASE("a truncated datagram keeps its whole frames and reports the tail", "[bebop][decoding]") {
  Bytes two = cat(acked(1, msg::take_off()), acked(2, msg::landing()));
  two.pop_back();
  const DecodedDatagram d = decode_datagram(two);
  CHECK(d.frames.size() == 1);
  CHECK_FALSE(d.error.empty());
  CHECK(decode_datagram(Bytes{0x04, 0x0B, 0x01, 0x03, 0, 0, 0}).frames.empty());  // size < 7
}

TEST_CASE("a frame of an unknown data type is skipped and the frames after it still arrive", "[bebop][decoding]") {
  // Type 9 does not exist; its size field (12) still says where the battery frame starts.
  const Bytes unknown{0x09, 0x7F, 0x05, 0x0C, 0, 0, 0, 0x00, 0x05, 0x01, 0x00, 0x11};
  const Bytes battery{0x02, 0x7F, 0x09, 0x0C, 0, 0, 0, 0x00, 0x05, 0x01, 0x00, 0x57};
  const DecodedDatagram d = decode_datagram(cat(unknown, battery));
  CHECK(d.error.empty());
  CHECK(d.unknown_type_frames == 1);
  REQUIRE(d.frames.size() == 1);
  CHECK(d.frames[0].seq == 0x09);
  DroneState s;
  REQUIRE(apply_event(d.frames[0].payload, s));
  CHECK(s.telemetry.battery_percent == 87);
  // Through the endpoint: the battery event is delivered, the unknown frame only counted.
  NetworkEndpoint controller(controller_outputs(std::chrono::milliseconds(150), 5));
  CHECK(controller.receive(cat(unknown, battery), NetworkEndpoint::Clock::now()).size() == 1);
  CHECK(controller.stats().unknown_type_frames == 1);
  CHECK(controller.stats().malformed == 0);
}

TEST_CASE("a short event is a decode error, not a crash", "[bebop][decoding]") {
  DroneState s;
  CHECK_THROWS_AS(apply_event(Bytes{0x01, 0x04, 0x06, 0x00, 0, 0}, s), DecodeError);
  CHECK_FALSE(apply_event(Bytes{0x01, 0x04, 0x63, 0x00}, s));  // unknown event: ignored
}

// Found by fuzz/bebop_event.cpp: a NaN altitude from the wire went into the telemetry.
TEST_CASE("an event carrying NaN or infinity is a decode error and changes nothing", "[bebop][decoding]") {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  DroneState s;
  REQUIRE(apply_event(msg::attitude_changed(0.1f, 0.2f, 0.0f), s));
  REQUIRE(apply_event(msg::altitude_changed(1.5), s));
  const Telemetry before = s.telemetry;
  CHECK_THROWS_AS(apply_event(msg::attitude_changed(0.3f, 0.4f, nan), s), DecodeError);
  CHECK_THROWS_AS(apply_event(msg::speed_changed(inf, 0, 0), s), DecodeError);
  CHECK_THROWS_AS(apply_event(msg::altitude_changed(std::numeric_limits<double>::infinity()), s), DecodeError);
  CHECK_THROWS_AS(apply_event(msg::setting_changed(ids::max_tilt_changed, 10, nan, 35), s), DecodeError);
  CHECK_THROWS_AS(apply_event(msg::camera_settings_changed(nan, 0, 0, 0, 0), s), DecodeError);
  CHECK(s.telemetry.roll_rad == before.roll_rad);  // not 0.3: nothing of the bad event is kept
  CHECK(s.telemetry.pitch_rad == before.pitch_rad);
  CHECK(s.telemetry.altitude_m == 1.5);
  CHECK_FALSE(s.max_tilt_deg);
  CHECK_FALSE(s.camera_hfov_deg);
}

TEST_CASE("a short event keeps the state it found", "[bebop][decoding]") {
  DroneState s;
  Bytes attitude = msg::attitude_changed(0.3f, 0.4f, 0.5f);
  attitude.pop_back();  // the yaw is cut short
  CHECK_THROWS_AS(apply_event(attitude, s), DecodeError);
  CHECK(s.telemetry.roll_rad == 0);
  Bytes versions = msg::product_version_changed("4.7.1", "HW_02");
  versions.pop_back();  // the hardware version has lost its NUL
  CHECK_THROWS_AS(apply_event(versions, s), DecodeError);
  CHECK(s.software_version.empty());
}

TEST_CASE("the sequence filter drops retransmissions and old frames, accepts wrap-around", "[bebop][sequence]") {
  SequenceFilter f;
  CHECK(f.accept(250));
  CHECK_FALSE(f.accept(250));  // retransmission
  CHECK(f.accept(252));
  CHECK_FALSE(f.accept(251));  // old, within 10
  CHECK(f.accept(2));          // 2 - 252 = -250 -> +256 = 6: new after wrap
  CHECK_FALSE(f.accept(1));    // old, just before the wrap
  CHECK(f.accept(200));        // a jump back of more than 10: peer restarted, accepted
}

TEST_CASE("an acked message is resent after the ack timeout with the same seq", "[bebop][sequence]") {
  using namespace std::chrono_literals;
  NetworkEndpoint controller(controller_outputs(150ms, 2));
  const auto t0 = NetworkEndpoint::Clock::now();
  controller.send(buffer_id::c2d_ack, msg::take_off());
  controller.send(buffer_id::c2d_ack, msg::landing());
  auto first = controller.flush(t0);
  REQUIRE(first.size() == 1);
  CHECK(first[0] == acked(1, msg::take_off()));  // one in flight: landing waits
  CHECK(controller.flush(t0 + 100ms).empty());
  CHECK(controller.flush(t0 + 150ms) == first);  // retransmission, same bytes
  CHECK(controller.stats().retransmissions == 1);
  // The drone's ack releases the next message.
  controller.receive(frame(DataType::ack, 139, 1, {1}), t0 + 160ms);
  auto next = controller.flush(t0 + 160ms);
  REQUIRE(next.size() == 1);
  CHECK(next[0] == acked(2, msg::landing()));
  // Without an ack it is given up after its retries.
  CHECK(controller.flush(t0 + 310ms).size() == 1);
  CHECK(controller.flush(t0 + 460ms).size() == 1);
  CHECK(controller.flush(t0 + 610ms).empty());
  CHECK(controller.stats().given_up == 1);
  CHECK(controller.idle());
}

TEST_CASE("a duplicated acked event is acked twice but delivered once", "[bebop][sequence]") {
  NetworkEndpoint controller(controller_outputs(std::chrono::milliseconds(150), 5));
  const auto now = NetworkEndpoint::Clock::now();
  const Bytes event = frame(DataType::data_with_ack, 126, 3, msg::flying_state_changed(FlyingStateCode::flying));
  CHECK(controller.receive(cat(event, event), now).size() == 1);
  const auto out = controller.flush(now);
  REQUIRE(out.size() == 1);
  CHECK(out[0] == cat(frame(DataType::ack, 254, 1, {3}), frame(DataType::ack, 254, 2, {3})));
  CHECK(controller.stats().duplicates_dropped == 1);
}

TEST_CASE("the emergency buffer retries forever and goes first", "[bebop][sequence]") {
  using namespace std::chrono_literals;
  NetworkEndpoint controller(controller_outputs(150ms, 1));
  const auto t0 = NetworkEndpoint::Clock::now();
  controller.send(buffer_id::c2d_non_ack, msg::pcmd({}));
  controller.send(buffer_id::c2d_emergency, msg::emergency());
  auto out = controller.flush(t0);
  REQUIRE(out.size() == 1);
  const DecodedDatagram d = decode_datagram(out[0]);
  REQUIRE(d.frames.size() == 2);
  CHECK(d.frames[0].buffer == buffer_id::c2d_emergency);
  for (int i = 1; i <= 20; ++i) CHECK(controller.flush(t0 + i * 150ms).size() == 1);
  CHECK(controller.stats().given_up == 0);
}

// The fake once dropped a ping whose sequence number repeated the last one (its filter ran
// first); libARNetwork answers every ping, so a client counting on pongs saw them stop.
TEST_CASE("every ping is answered, one repeating the last sequence number too", "[bebop][sequence]") {
  NetworkEndpoint drone(drone_outputs(std::chrono::milliseconds(150), 5), drone_inputs());
  const auto now = NetworkEndpoint::Clock::now();
  const Bytes stamp{0xD2, 0x04, 0, 0, 0x00, 0x65, 0xCD, 0x1D};
  const Bytes ping = frame(DataType::data, buffer_id::ping, 3, stamp);
  CHECK(drone.receive(ping, now).empty());
  CHECK(drone.receive(ping, now).empty());
  const auto out = drone.flush(now);
  REQUIRE(out.size() == 1);
  CHECK(out[0] ==
        cat(frame(DataType::data, buffer_id::pong, 1, stamp), frame(DataType::data, buffer_id::pong, 2, stamp)));
  CHECK(drone.stats().pings_received == 2);
}

// The fake once acked and applied a command on any buffer; the drone reads only 10, 11 and 12
// and drops the rest without an ack, so a client sending elsewhere flew the fake but not the drone.
TEST_CASE("the drone neither acks nor delivers a command on a buffer it does not read", "[bebop][sequence]") {
  NetworkEndpoint drone(drone_outputs(std::chrono::milliseconds(150), 5), drone_inputs());
  const auto now = NetworkEndpoint::Clock::now();
  CHECK(drone.receive(frame(DataType::data_with_ack, 13, 1, msg::take_off()), now).empty());
  CHECK(drone.receive(frame(DataType::data, buffer_id::d2c_event, 1, msg::take_off()), now).empty());
  CHECK(drone.flush(now).empty());
  CHECK(drone.stats().foreign_frames == 2);
  // The same command on an input buffer, acked or not, is delivered (and acked when asked).
  CHECK(drone.receive(frame(DataType::data, buffer_id::c2d_non_ack, 1, msg::take_off()), now).size() == 1);
  CHECK(drone.receive(acked(1, msg::take_off()), now).size() == 1);
  const auto out = drone.flush(now);
  REQUIRE(out.size() == 1);
  CHECK(out[0] == frame(DataType::ack, buffer_id::ack_of(buffer_id::c2d_ack), 1, {1}));
}
