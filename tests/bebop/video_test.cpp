// RTP/H.264 packetising and depacketising, and the fake's video decoded by the driver.
#include <catch2/catch.hpp>

#include <opencv2/core.hpp>

#include "loopback.hpp"
#include "semvtr/drone/bebop/rtp.hpp"

using namespace semvtr;
using namespace semvtr::bebop;
using namespace semvtr::bebop::testing;
using namespace std::chrono_literals;

namespace {

// An Annex-B access unit of NAL units of the given sizes (types 7, 8, 5: SPS, PPS, IDR slice).
Bytes access_unit(const std::vector<std::size_t>& sizes) {
  const std::uint8_t types[] = {0x67, 0x68, 0x65};
  Bytes out;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    out.insert(out.end(), {0, 0, 0, 1, types[i % 3]});
    for (std::size_t k = 1; k < sizes[i]; ++k) out.push_back(static_cast<std::uint8_t>(1 + k % 200));
  }
  return out;
}

std::optional<Bytes> depacketize(H264Depacketizer& d, const std::vector<Bytes>& packets) {
  std::optional<Bytes> unit;
  for (const auto& p : packets) {
    const auto rtp = parse_rtp(p);
    REQUIRE(rtp);
    if (auto u = d.push(*rtp)) unit = std::move(u);
  }
  return unit;
}

}  // namespace

TEST_CASE("an access unit survives packetising into single NALs and FU-A and back", "[bebop][video]") {
  const Bytes unit = access_unit({20, 8, 3000});
  std::uint16_t seq = 65534;  // wraps during the unit
  const auto packets = packetize_h264(unit, seq, 9000, kBebopSsrc, 1000);
  REQUIRE(packets.size() == 2 + 4);  // SPS, PPS alone; 2999 bytes after the NAL header in 998-byte fragments
  CHECK(seq == static_cast<std::uint16_t>(65534 + 6));
  for (std::size_t i = 0; i < packets.size(); ++i) {
    const auto rtp = parse_rtp(packets[i]);
    REQUIRE(rtp);
    CHECK(rtp->marker == (i + 1 == packets.size()));
    CHECK(rtp->payload_type == kRtpPayloadType);
    CHECK(rtp->timestamp == 9000);
    CHECK(packets[i].size() <= 12 + 1000);
  }
  CHECK((parse_rtp(packets[2])->payload[0] & 0x1F) == 28);  // FU-A
  H264Depacketizer d;
  const auto back = depacketize(d, packets);
  REQUIRE(back);
  CHECK(*back == unit);
  CHECK(d.lost_packets() == 0);
}

TEST_CASE("a lost FU-A fragment drops only its NAL unit", "[bebop][video]") {
  const Bytes unit = access_unit({20, 8, 3000});
  std::uint16_t seq = 0;
  auto packets = packetize_h264(unit, seq, 0, kBebopSsrc, 1000);
  packets.erase(packets.begin() + 3);  // a middle fragment of the IDR slice
  H264Depacketizer d;
  const auto back = depacketize(d, packets);
  REQUIRE(back);
  CHECK(*back == access_unit({20, 8}));
  CHECK(d.lost_packets() == 1);
}

TEST_CASE("STAP-A packets and RTP header extensions are read", "[bebop][video]") {
  // V=2, X=1, marker, PT 96, seq 1, ts 0, ssrc; extension of one word; STAP-A with two NALs.
  const Bytes packet{0x90, 0xE0, 0, 1, 0, 0, 0,    0, 0x41, 0x52, 0x53, 0x53, 0xBE, 0xDE,
                     0,    1,    1, 2, 3, 4, 0x18, 0, 2,    0x67, 0xAA, 0,    1,    0x68};
  const auto rtp = parse_rtp(packet);
  REQUIRE(rtp);
  CHECK(rtp->ssrc == kBebopSsrc);
  H264Depacketizer d;
  const auto unit = d.push(*rtp);
  REQUIRE(unit);
  CHECK(*unit == Bytes{0, 0, 0, 1, 0x67, 0xAA, 0, 0, 0, 1, 0x68});
  CHECK_FALSE(parse_rtp(Bytes{0x80, 0x60, 0, 1}).has_value());  // shorter than a header
}

// Found by fuzz/rtp_h264.cpp: a zero-length STAP-A entry became a bare start code.
TEST_CASE("an empty NAL unit in a STAP-A packet is skipped", "[bebop][video]") {
  const Bytes packet{0x80, 0xE0, 0, 1, 0, 0, 0, 0, 0x41, 0x52, 0x53, 0x53, 0x18, 0, 2, 0x67, 0xAA, 0, 0, 0, 1, 0x68};
  H264Depacketizer d;
  const auto unit = d.push(*parse_rtp(packet));
  REQUIRE(unit);
  CHECK(*unit == Bytes{0, 0, 0, 1, 0x67, 0xAA, 0, 0, 0, 1, 0x68});
}

TEST_CASE("the fake's camera view arrives as H.264 and decodes into frames", "[bebop][video]") {
  const FakeBebopOptions o = video_options(15);
  FakeBebop fake(o);
  fake.start();
  BebopLink link(video_link_config(fake));
  link.connect();
  auto frame = next_picture(link, 5s);
  REQUIRE(frame);
  CHECK(frame->image.cols == 160);
  CHECK(frame->image.rows == 96);
  CHECK(frame->image.type() == CV_8UC3);
  CHECK(link.camera() == CameraSize{160, 96});
  CHECK(eventually([&] { return link.frames_decoded() >= 5; }, 5s));
  CHECK(fake.stats().video_enabled);
  CHECK(eventually([&] { return fake.stats().receiver_reports >= 1; }, 3s));

  // The picture is the simulator's view from the fake's pose, up to coding loss.
  frame = link.next_frame(1s);
  REQUIRE(frame);
  CHECK(difference_from_view(o, fake, frame->image) < 12);
}

TEST_CASE("joined in the middle of an intra refresh, the first picture is whole and within two refresh periods",
          "[bebop][video]") {
  FakeBebopOptions o = video_options(15);  // a refresh wave every second, 15 pictures
  o.video_refresh = VideoRefresh::intra;
  o.video_skip_frames = 15 + 3;  // three pictures into the second wave
  FakeBebop fake(o);
  fake.start();
  BebopLink link(video_link_config(fake));
  link.connect();
  REQUIRE(eventually([&] { return fake.stats().video_frames_sent >= 1; }, 5s));
  const auto joined = std::chrono::steady_clock::now();
  const auto frame = next_picture(link, 5s);
  REQUIRE(frame);
  const std::chrono::duration<double> waited = std::chrono::steady_clock::now() - joined;
  const auto sent = fake.stats().video_frames_sent;
  INFO("first picture " << waited.count() << " s and " << sent << " pictures after joining");
  CHECK(sent >= 30 - 18 + 1);  // not before the next wave (at picture 30) has begun ...
  CHECK(sent <= 2 * 15 + 1);   // ... and by the end of it (a wave is shorter than its period)
  CHECK(waited < 2.5s);        // two periods and some slack for a loaded machine
  CHECK(difference_from_view(o, fake, frame->image) < 12);
}

TEST_CASE("the fake's video latency delays each picture from its rendering to its sending", "[bebop][video]") {
  // 15 pictures a second, a latency of 400 ms without jitter: nothing arrives in the first 400 ms
  // after the video is enabled (the first picture is rendered at most 67 ms after it), and then
  // every picture as its turn comes.
  FakeBebopOptions o = video_options(15);
  o.video_latency_ms = 400;
  o.video_latency_jitter_ms = 0;
  FakeBebop fake(o);
  fake.start();
  BebopLink link(video_link_config(fake));
  link.connect();
  REQUIRE(eventually([&] { return fake.stats().video_enabled; }, 5s));
  const auto enabled = std::chrono::steady_clock::now();
  REQUIRE(eventually([&] { return link.frames_decoded() >= 1; }, 5s));
  const std::chrono::duration<double> first = std::chrono::steady_clock::now() - enabled;
  CHECK(first.count() >= 0.4 - 0.01);
  CHECK(first.count() < 0.4 + 0.067 + 0.5);  // slack for a loaded machine
  // Once the pipe is full, pictures arrive at the stream's rate: 15 more within about a second.
  const auto n = link.frames_decoded();
  CHECK(eventually([&] { return link.frames_decoded() >= n + 15; }, 3s));
}

TEST_CASE("reordered RTP datagrams come out in sequence, and a lasting gap is skipped", "[bebop][video]") {
  RtpReorderBuffer r(3);
  const auto d = [](std::uint8_t tag) { return Bytes{tag}; };
  CHECK(r.push(65535, d(1)) == std::vector<Bytes>{d(1)});
  CHECK(r.push(1, d(3)).empty());                            // 0 is missing: held
  CHECK(r.push(0, d(2)) == std::vector<Bytes>{d(2), d(3)});  // across the wrap
  CHECK(r.push(0, d(2)).empty());                            // duplicate
  CHECK(r.push(3, d(5)).empty());                            // 2 never comes ...
  CHECK(r.push(4, d(6)).empty());
  CHECK(r.push(5, d(7)).empty());
  CHECK(r.push(6, d(8)) == std::vector<Bytes>{d(5), d(6), d(7), d(8)});  // ... given up
}

TEST_CASE("a receiver report is laid out as RFC 3550 says", "[bebop][video]") {
  ReceptionReport rr;
  rr.source_ssrc = kBebopSsrc;
  rr.fraction_lost = 64;
  rr.cumulative_lost = 3;
  rr.extended_highest_seq = 0x00010005;
  CHECK(rtcp_receiver_report(0x01020304, rr) == Bytes{0x81, 201, 0, 7, 1, 2, 3, 4, 0x41, 0x52, 0x53,
                                                      0x53, 64,  0, 0, 3, 0, 1, 0, 5,    0,    0,
                                                      0,    0,   0, 0, 0, 0, 0, 0, 0,    0});
}

TEST_CASE("video at the Bebop's own 856 x 480 decodes into whole pictures", "[bebop][video]") {
  // 856 * 3 bytes is not a multiple of swscale's SIMD width: its rows need padded buffers.
  FakeBebopOptions o = fake_options();
  o.world.camera.width_px = 856;
  o.world.camera.height_px = 480;
  o.video = true;
  o.video_fps = 10;
  FakeBebop fake(o);
  fake.start();
  BebopLink link(video_link_config(fake));
  link.connect();
  REQUIRE(eventually([&] { return link.frames_decoded() >= 3; }, 10s));
  const auto frame = link.next_frame(1s);
  REQUIRE(frame);
  CHECK(frame->image.size() == cv::Size(856, 480));
  CHECK(frame->image.isContinuous());
}
