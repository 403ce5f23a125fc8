// Writes the seed corpus of every harness (fuzz/corpus/<harness>/<seed>) from the project's own
// encoders, so that the seeds are valid inputs: `fuzz_make_corpus fuzz/corpus`.
// The text seeds (requests, messages, manifests) are written here as they are on the wire.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "detail/manifest_json.hpp"
#include "semvtr/drone/bebop/handshake.hpp"
#include "semvtr/drone/bebop/messages.hpp"
#include "semvtr/drone/bebop/rtp.hpp"
#include "semvtr/storage/keyframe_codec.hpp"

namespace {

namespace fs = std::filesystem;
using namespace semvtr;
using namespace semvtr::bebop;

fs::path g_root;

void seed(const std::string& harness, const std::string& name, const std::string& bytes) {
  fs::create_directories(g_root / harness);
  std::ofstream(g_root / harness / name, std::ios::binary) << bytes;
}
void seed(const std::string& harness, const std::string& name, const Bytes& bytes) {
  seed(harness, name, std::string(bytes.begin(), bytes.end()));
}

// A u16 little-endian length, then the bytes: one chunk of fuzz::Input.
void append_chunk(Bytes& out, const Bytes& chunk) {
  out.push_back(static_cast<std::uint8_t>(chunk.size()));
  out.push_back(static_cast<std::uint8_t>(chunk.size() >> 8));
  out.insert(out.end(), chunk.begin(), chunk.end());
}

void bebop_seeds() {
  Bytes datagram;
  append_frame(datagram, {DataType::data_with_ack, buffer_id::d2c_event, 3,
                          msg::flying_state_changed(FlyingStateCode::hovering)});
  append_frame(datagram, {DataType::data, buffer_id::d2c_navdata, 9, msg::attitude_changed(0.1f, -0.2f, 1.5f)});
  seed("bebop_frame", "events", datagram);
  seed("bebop_frame", "ack", encode_frame({DataType::ack, buffer_id::ack_of(buffer_id::c2d_ack), 1, {1}}));
  seed("bebop_frame", "ping", encode_frame({DataType::data, buffer_id::ping, 1, Bytes(8, 0)}));
  Bytes events;
  for (const Bytes& e :
       {msg::battery_state_changed(87), msg::speed_changed(0.5f, -0.25f, 0.1f),
        msg::attitude_changed(0.1f, -0.2f, 1.5f), msg::altitude_changed(1.25),
        msg::setting_changed(ids::max_tilt_changed, 10, 5, 35), msg::product_version_changed("4.7.1", "HW_02"),
        msg::video_enable_changed(VideoStateCode::enabled), msg::camera_settings_changed(80, 35, -35, 35, -35),
        msg::alert_state_changed(AlertCode::low_battery)})
    append_chunk(events, e);
  seed("bebop_event", "events", events);
  seed("bebop_handshake", "request", encode_request({43210, "computer", "semvtr", 55004, 55005}));
  seed("bebop_handshake", "reply", encode_reply({0, 54321, 5004, 5005}));
  seed("bebop_handshake", "node-bebop",
       std::string(R"({"d2c_port":"43210","controller_type":"pc","controller_name":"node-bebop"})"));
}

void rtp_seeds() {
  const Bytes unit = {0,    0, 0, 1, 0x67, 0x42, 0x00, 0x1F, 0,    0,    0,    1,    0x68, 0xCE, 0x3C,
                      0x80, 0, 0, 1, 0x65, 0x88, 0x84, 0x21, 0xA0, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66};
  Bytes input{4};  // max_payload 7: the IDR slice goes as FU-A fragments
  append_chunk(input, unit);
  input.push_back(16);  // reorder window
  std::uint16_t seq = 100;
  auto datagrams = packetize_h264(unit, seq, 9000, kBebopSsrc, 7);
  std::swap(datagrams[1], datagrams[2]);  // one out of order
  for (const Bytes& d : datagrams) append_chunk(input, d);
  seed("rtp_h264", "fragments", input);

  // An intra refresh wave's start, no IDR: SPS, PPS, a recovery point SEI (recovery_frame_cnt
  // ue "011" = 2) and a P slice; then two P pictures, the second of them whole.
  const Bytes wave = {0, 0, 0, 1, 0x67, 0x42, 0x00, 0x1F, 0,    0, 0, 1, 0x68, 0xCE, 0x3C, 0x80,
                      0, 0, 0, 1, 0x06, 0x06, 0x01, 0x71, 0x80, 0, 0, 0, 1,    0x41, 0x9A, 0x11};
  const Bytes p_picture = {0, 0, 0, 1, 0x41, 0x9A, 0x22};
  Bytes refresh{200};  // max_payload: every NAL unit in one datagram
  append_chunk(refresh, wave);
  refresh.push_back(16);
  for (std::uint32_t i = 0; i < 3; ++i)
    for (const Bytes& d : packetize_h264(i == 0 ? wave : p_picture, seq, 9000 + 3000 * i, kBebopSsrc, 200))
      append_chunk(refresh, d);
  seed("rtp_h264", "refresh", refresh);
}

Keyframe keyframe(double t, bool all_fields) {
  Keyframe k;
  k.timestamp_s = t;
  k.T_world_body = Pose{1.5 * t, 2, 1.5, 0.25};
  if (all_fields) k.heading_rad = 0.3, k.altitude_m = 1.4;
  k.scene.objects.push_back({56, "chair", {10, 20, 60, 120.5f}, 0.9f});
  k.scene.objects.push_back({62, "tv", {-3, 0, 300, 200}, 0.55f});
  return k;
}

void storage_seeds() {
  seed("keyframe_codec", "pose", encode_keyframe(keyframe(1, false)));
  seed("keyframe_codec", "all-fields", encode_keyframe(keyframe(2, true)));
  seed("keyframe_codec", "empty", encode_keyframe(Keyframe{}));
  Bytes file = keyframe_file_header();
  for (int i = 0; i < 3; ++i) {
    const Bytes record = encode_record(keyframe(i, i == 1));
    file.insert(file.end(), record.begin(), record.end());
  }
  seed("route_file", "three-keyframes", file);
  file.resize(file.size() - 5);
  seed("route_file", "torn-tail", file);
  RouteManifest m;
  m.id = "lab-loop";
  m.name = "Lab loop";
  m.created_utc = "2026-12-12T15:02:52.123Z";
  m.keyframe_count = 3;
  m.complete = true;
  m.camera = {856, 480};
  m.config = {{"matcher", {{"window", 5}}}};
  m.metadata = {{"world", "sfu-arena"}, {"path_length_m", 12.5}};
  seed("manifest_json", "complete", detail::manifest_to_json(m).dump(2));
  m.complete = false;
  m.keyframe_count = 0;
  seed("manifest_json", "unfinished", detail::manifest_to_json(m).dump());
}

void world_seeds(const fs::path& source_dir) {
  std::ifstream in(source_dir / "drone" / "worlds" / "sfu-arena.json");
  seed("world_json", "sfu-arena", std::string(std::istreambuf_iterator<char>(in), {}));
  seed("world_json", "minimal",
       std::string(R"({"format":"semvtr-world/1","arena":{"min":[0,0],"max":[4,3],"ceiling_m":2.5},
"walls":[{"from":[2,0],"to":[2,1],"height_m":2}],
"objects":[{"id":"c","class":"chair","position":[1,2,0],"size":[0.5,0.5,0.9],"yaw_deg":0,"detectability":1}],
"camera":{"width_px":640,"height_px":480,"hfov_deg":80,"pitch_deg":-5,"fps":30},
"detector":{"rate_hz":15,"recall":0.9,"min_box_px":8,"min_visible_fraction":0.3,"bbox_sigma":0.02,
 "confidence":{"mean":0.8,"sigma":0.1},"false_positives_per_frame":0.1,
 "confusions":[{"from":"chair","to":"couch","p":0.1}],"class_recall":{"tv":0.5}},
"vehicle":{"max_speed_mps":1,"max_yaw_rate_dps":90,"response_time_s":0.2,"drift_sigma_mps":0.01,"radius_m":0.25},
"teach":{"path":[[0.5,0.5],[3.5,0.5],[3.5,2.5]],"altitude_m":1.5,"speed_mps":0.3,"corner_radius_m":0.3},
"repeat":{"start_radius_m":0.3,"altitudes_m":[1.2,1.5],"random_heading":true,"success_radius_m":0.5,"time_limit_factor":4}})"));
}

// Requests in the http_api harness's format; the tokens are api_fixture.hpp's.
void api_seeds() {
  const std::string op = "Authorization: Bearer operator-token-0123456789abcdef\n";
  const std::string obs = "Authorization: Bearer observer-token-0123456789abcdef\n";
  const std::string json = "Content-Type: application/json\n";
  const std::pair<const char*, std::string> requests[] = {
      {"status", "GET /api/status\n" + obs + "\n"},
      {"route", "GET /api/routes/lab-loop\n" + obs + "\n"},
      {"keyframe", "GET /api/routes/lab-loop/keyframes/1\n" + obs + "\n"},
      {"thumbnail",
       "GET /api/routes/lab-loop/keyframes/0/thumbnail.jpg\nCookie: semvtr_token=observer-token-0123456789abcdef\n\n"},
      {"routes",
       "GET /api/routes\nCookie: a=b; semvtr_token=operator-token-0123456789abcdef\nOrigin: "
       "http://127.0.0.1:8080\nHost: 127.0.0.1:8080\n\n"},
      {"rename", "PATCH /api/routes/lab-loop\n" + op + json + "\n{\"name\":\"Lab loop 2\"}"},
      {"delete", "DELETE /api/routes/lab-loop\n" + op + "\n"},
      {"teach", "POST /api/teach\n" + op + json + "X-Fuzz-Flying: 1\n\n{\"name\":\"Hall\",\"pilot\":\"manual\"}"},
      {"repeat", "POST /api/repeat\n" + op + json +
                     "\n{\"route\":\"lab-loop\",\"profile\":\"paper\",\"config\":{\"matcher\":{\"window\":4}}}"},
      {"land", "POST /api/drone/land\n" + op + "X-Fuzz-Flying: 1\n\n"},
      {"config", "GET /api/config?profile=paper\n" + obs + "\n"},
      {"world", "GET /api/world\n" + obs + "\n"},
      {"openapi", "GET /api/openapi.json\n" + obs + "\n"},
      {"static", "GET /js/app.js\n\n"},
      {"token-redirect", "GET /?token=observer-token-0123456789abcdef\n\n"},
      {"upgrade",
       "GET /api/stream\nUpgrade: websocket\nOrigin: http://localhost:8080\nHost: localhost:8080\n" + obs + "\n"},
  };
  for (const auto& [name, text] : requests) seed("http_api", name, text);
  seed("ws_message", "operator-sticks", std::string("\x03") + R"({"type":"ping","id":7}
{"type":"stick","forward":0.5,"lateral":-0.25,"vertical":0,"yaw_rate":0.1}
{"type":"stop"}
{"type":"emergency"})");
  seed("ws_message", "observer", std::string("\x00", 1) + R"({"type":"stick","forward":1}
{"type":"ping"})");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: fuzz_make_corpus CORPUS_DIR SOURCE_DIR\n");
    return 2;
  }
  g_root = argv[1];
  bebop_seeds();
  rtp_seeds();
  storage_seeds();
  world_seeds(argv[2]);
  api_seeds();
  return 0;
}
