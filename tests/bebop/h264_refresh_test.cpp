// Video without key frames: the Bebop refreshes its picture by waves of intra macroblocks
// (announced by recovery point SEIs) instead of IDR pictures. The decoder shows a picture only
// once it is whole: from an IDR, or from the end of the first refresh wave it saw whole.
#include <catch2/catch.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "bebop/detail/h264_codec.hpp"
#include "bebop/detail/h264_nal.hpp"
#include "semvtr/drone/bebop/rtp.hpp"

using namespace semvtr::bebop;
using namespace semvtr::bebop::detail;

namespace {

constexpr int kInterval = 15;  // pictures from one IDR or refresh wave to the next
constexpr int kFrames = 4 * kInterval;
constexpr int kJoin = kInterval + 3;  // three pictures into the second wave

// A textured scene panning 2 pixels a picture: P pictures carry it, so a picture decoded
// without its references is visibly wrong.
cv::Mat scene(int index) {
  static const cv::Mat texture = [] {
    cv::Mat t(96, 160 + 2 * kFrames, CV_8UC3);
    cv::randu(t, 0, 255);
    cv::GaussianBlur(t, t, cv::Size(0, 0), 3);
    cv::normalize(t, t, 0, 255, cv::NORM_MINMAX);
    return t;
  }();
  return texture(cv::Rect(2 * index, 0, 160, 96)).clone();
}

std::vector<Bytes> encode_clip(bool intra_refresh) {
  H264Encoder encoder(
      {.width = 160, .height = 96, .fps = 15, .key_interval = kInterval, .intra_refresh = intra_refresh});
  std::vector<Bytes> units;
  for (int i = 0; i < kFrames; ++i) units.push_back(encoder.encode(scene(i)));
  return units;
}

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  const cv::Scalar m = cv::mean(diff);
  return (m[0] + m[1] + m[2]) / 3;
}

// The indices of the pictures the decoder shows when it gets the units from `join` on; each
// shown picture is checked against the scene it encodes.
std::vector<int> shown_from(H264Decoder& decoder, const std::vector<Bytes>& units, int join) {
  std::vector<int> shown;
  for (int i = join; i < static_cast<int>(units.size()); ++i) {
    const auto picture = decoder.decode(units[i]);
    if (!picture) continue;
    shown.push_back(i);
    INFO("picture " << i);
    CHECK(mean_abs_diff(*picture, scene(i)) < 6);  // whole: no grey or stale parts
  }
  return shown;
}

std::optional<int> recovery_point(const Bytes& unit) {
  for (const auto nal : split_annex_b(unit))
    if (auto count = recovery_frame_count(nal)) return count;
  return std::nullopt;
}

Bytes annex_b(std::initializer_list<Bytes> nals) {
  Bytes out;
  for (const Bytes& n : nals) {
    out.insert(out.end(), {0, 0, 0, 1});
    out.insert(out.end(), n.begin(), n.end());
  }
  return out;
}

}  // namespace

TEST_CASE("a recovery point SEI's recovery_frame_cnt is read past other messages and escapes", "[bebop][video][h264]") {
  // x264's: payload 6, size 2, ue(v) 0001001 = 2^3 - 1 + 1 = 8, then the flags.
  CHECK(recovery_frame_count(Bytes{0x06, 0x06, 0x02, 0x13, 0x10, 0x80}) == 8);
  // User data (type 5) of 3 bytes 00 00 01, escaped as 00 00 03 01; then ue(v) 1 = 0.
  CHECK(recovery_frame_count(Bytes{0x06, 0x05, 0x03, 0, 0, 3, 1, 0x06, 0x01, 0x84, 0x80}) == 0);
  CHECK_FALSE(recovery_frame_count(Bytes{0x06, 0x05, 0x01, 0x42, 0x80}));  // no recovery point
  CHECK_FALSE(recovery_frame_count(Bytes{0x06, 0x06, 0x09, 0x13}));        // cut short
  CHECK_FALSE(recovery_frame_count(Bytes{0x41, 0x06, 0x01, 0x84}));        // a slice, not an SEI
}

TEST_CASE("the gate opens at an IDR, or recovery_frame_cnt units after a recovery point", "[bebop][video][h264]") {
  const Bytes p_slice = annex_b({{0x41, 0x9A}});
  const Bytes wave_start = annex_b({{0x67, 0x42}, {0x68, 0xCE}, {0x06, 0x06, 0x02, 0x13, 0x10, 0x80}, {0x41, 0x9A}});
  RecoveryGate gate;
  CHECK_FALSE(gate.admit(p_slice));  // joined mid-stream: nothing announced yet
  CHECK_FALSE(gate.admit(wave_start));
  for (int i = 1; i < 8; ++i) CHECK_FALSE(gate.admit(p_slice));
  CHECK(gate.admit(p_slice));  // the 8th after the SEI: the recovery point
  CHECK(gate.admit(p_slice));  // and every one after it
  gate.reset();
  CHECK_FALSE(gate.admit(p_slice));
  CHECK(gate.admit(annex_b({{0x67, 0x42}, {0x68, 0xCE}, {0x65, 0x88}})));  // an IDR at once
}

TEST_CASE("a stream that announces no refresh is shown a fallback's pictures after its SPS", "[bebop][video][h264]") {
  const Bytes p_slice = annex_b({{0x41, 0x9A}});
  RecoveryGate gate(4);
  CHECK_FALSE(gate.admit(p_slice));  // no SPS yet: the count has not begun
  CHECK_FALSE(gate.admit(annex_b({{0x67, 0x42}, {0x68, 0xCE}, {0x41, 0x9A}})));
  for (int i = 1; i < 4; ++i) CHECK_FALSE(gate.admit(p_slice));
  CHECK(gate.admit(p_slice));  // the 4th after the SPS
}

TEST_CASE("an intra-refresh stream has one IDR, at its start, and a recovery point at each wave",
          "[bebop][video][h264]") {
  const auto units = encode_clip(true);
  for (int i = 0; i < kFrames; ++i) {
    INFO("unit " << i);
    CHECK(contains(units[i], nal_type::idr_slice) == (i == 0));
    const bool wave = i > 0 && i % kInterval == 0;
    CHECK(recovery_point(units[i]).has_value() == wave);
    CHECK(contains(units[i], nal_type::sps) == (i % kInterval == 0));  // a late receiver needs them
    if (wave) CHECK(*recovery_point(units[i]) < kInterval);
  }
}

TEST_CASE("joined in the middle of a wave, the picture shows at the end of the next wave, whole",
          "[bebop][video][h264]") {
  const auto units = encode_clip(true);
  H264Decoder decoder;
  const auto shown = shown_from(decoder, units, kJoin);
  const int next_wave = 2 * kInterval;
  const int recovery = recovery_point(units[next_wave]).value_or(-1);
  REQUIRE_FALSE(shown.empty());
  CHECK(shown.front() == next_wave + recovery);
  CHECK(shown.front() - kJoin < 2 * kInterval);                      // a wave's wait and its length
  CHECK(static_cast<int>(shown.size()) == kFrames - shown.front());  // then every picture
  CHECK(decoder.synchronised());
}

TEST_CASE("joined in the middle of an IDR stream, the picture shows from the next IDR", "[bebop][video][h264]") {
  const auto units = encode_clip(false);
  for (int i = 0; i < kFrames; ++i) CHECK(contains(units[i], nal_type::idr_slice) == (i % kInterval == 0));
  H264Decoder decoder;
  const auto shown = shown_from(decoder, units, kJoin);
  REQUIRE_FALSE(shown.empty());
  CHECK(shown.front() == 2 * kInterval);
  CHECK(static_cast<int>(shown.size()) == kFrames - 2 * kInterval);
}

TEST_CASE("a restarted decoder forgets its pictures and waits for the next refresh", "[bebop][video][h264]") {
  const auto units = encode_clip(true);
  H264Decoder decoder;
  for (int i = 0; i < kJoin - 2; ++i) decoder.decode(units[i]);  // a first session, from the IDR
  CHECK(decoder.synchronised());
  decoder.restart();
  CHECK_FALSE(decoder.synchronised());
  const auto shown = shown_from(decoder, units, kJoin);  // two pictures were lost meanwhile
  REQUIRE_FALSE(shown.empty());
  CHECK(shown.front() == 2 * kInterval + recovery_point(units[2 * kInterval]).value_or(-1));
}

TEST_CASE("a damaged unit closes the gate until a refresh that begins after it", "[bebop][video][h264]") {
  const Bytes p_slice = annex_b({{0x41, 0x9A}});
  const Bytes idr = annex_b({{0x67, 0x42}, {0x68, 0xCE}, {0x65, 0x88}});
  const Bytes wave_start = annex_b({{0x67, 0x42}, {0x68, 0xCE}, {0x06, 0x06, 0x02, 0x13, 0x10, 0x80}, {0x41, 0x9A}});
  RecoveryGate gate;
  REQUIRE(gate.admit(idr));
  CHECK_FALSE(gate.admit(p_slice, true));
  CHECK_FALSE(gate.open());
  CHECK_FALSE(gate.admit(p_slice));
  CHECK_FALSE(gate.admit(idr, true));  // a damaged IDR is no whole picture either
  CHECK_FALSE(gate.admit(wave_start));
  for (int i = 1; i < 8; ++i) CHECK_FALSE(gate.admit(p_slice));
  CHECK(gate.admit(p_slice));  // 8 after the wave's SEI
  // A wave announced before a loss does not repair it: 3 units into a wave, a loss; the wave's
  // end passes shut, the next IDR opens.
  CHECK_FALSE(gate.admit(p_slice, true));
  CHECK_FALSE(gate.admit(wave_start));
  for (int i = 0; i < 3; ++i) CHECK_FALSE(gate.admit(p_slice));
  CHECK_FALSE(gate.admit(p_slice, true));
  for (int i = 0; i < 10; ++i) CHECK_FALSE(gate.admit(p_slice));
  CHECK(gate.admit(idr));
}

TEST_CASE("the depacketizer marks the units a gap in sequence numbers touches", "[bebop][video][rtp]") {
  std::uint16_t seq = 100;
  std::vector<std::vector<Bytes>> units;  // datagrams of four units of three NAL units each
  for (std::uint32_t ts = 0; ts < 4; ++ts) {
    const Bytes unit = annex_b({Bytes(300, 0x41), Bytes(300, 0x41), Bytes(300, 0x41)});
    units.push_back(packetize_h264(unit, seq, ts * 3000, 7, 400));
    REQUIRE(units.back().size() == 3);
  }
  H264Depacketizer d;
  const auto feed = [&](std::size_t unit, std::initializer_list<std::size_t> packets) {
    std::optional<Bytes> out;
    for (const std::size_t i : packets)
      if (auto u = d.push(*parse_rtp(units[unit][i]))) out = std::move(u);
    return out;
  };
  REQUIRE(feed(0, {0, 1, 2}));
  CHECK_FALSE(d.damaged());
  REQUIRE(feed(1, {0, 2}));  // the middle one lost
  CHECK(d.damaged());
  // Unit 2 loses its last packet (the marker): it is given out when unit 3 begins, damaged, and
  // unit 3 is marked too (the lost packet might have been its first).
  CHECK_FALSE(feed(2, {0, 1}));
  REQUIRE(feed(3, {0}));
  CHECK(d.damaged());
  REQUIRE(feed(3, {1, 2}));
  CHECK(d.damaged());
  CHECK(d.lost_packets() == 2);
}

TEST_CASE("after a packet lost mid-picture the decoder shows nothing until the next wave's end",
          "[bebop][video][h264]") {
  // Unit 20 loses one of its packets (the 7th of kInterval 15: waves start at 15, 30, 45).
  const auto units = encode_clip(true);
  constexpr int kLost = kInterval + 5;
  H264Decoder decoder;
  H264Depacketizer depacketizer;
  std::uint16_t seq = 0;
  std::vector<int> shown;
  for (int i = 0; i < kFrames; ++i) {
    const auto packets = packetize_h264(units[i], seq, static_cast<std::uint32_t>(i) * 6000, 7, 200);
    if (i == kLost) REQUIRE(packets.size() >= 3);
    for (std::size_t k = 0; k < packets.size(); ++k) {
      if (i == kLost && k == 1) continue;
      const auto unit = depacketizer.push(*parse_rtp(packets[k]));
      if (!unit) continue;
      const auto picture = decoder.decode(*unit, depacketizer.damaged());
      if (!picture) continue;
      shown.push_back(i);
      INFO("picture " << i);
      CHECK(mean_abs_diff(*picture, scene(i)) < 6);  // whole: no hole, no stale part
    }
  }
  const int reopened = 2 * kInterval + recovery_point(units[2 * kInterval]).value_or(-1);
  std::vector<int> expected;
  for (int i = 0; i < kFrames; ++i)
    if (i < kLost || i >= reopened) expected.push_back(i);
  CHECK(shown == expected);
}
