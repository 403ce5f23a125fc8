#include "detail/flight_codec.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>

#include "detail/little_endian.hpp"
#include "semvtr/core/coco.hpp"
#include "semvtr/storage/keyframe_codec.hpp"
#include "semvtr/storage/store_error.hpp"

namespace semvtr::detail {
namespace {

constexpr std::uint16_t kCocoName = 0xFFFF;  // a detection's name is coco_class_name(class_id)
constexpr int kLastState = static_cast<int>(MissionState::aborted);

[[noreturn]] void bad(const std::string& what) {
  throw StoreError(StoreError::Kind::corrupt, "flight record: " + what);
}

// Appends little-endian values to a growing payload.
class Encoder {
 public:
  explicit Encoder(FlightRecordType type) { u8(static_cast<std::uint8_t>(type)); }
  void u8(std::uint8_t v) { at(1).u8(v); }
  void u16(std::uint16_t v) { at(2).u16(v); }
  void i32(std::int32_t v) { at(4).u32(static_cast<std::uint32_t>(v)); }
  void f32(float v) { at(4).f32(v); }
  void f64(double v) { at(8).f64(v); }
  void flag_bits(std::initializer_list<bool> bits) {
    std::uint8_t v = 0, bit = 1;
    for (const bool b : bits)
      v = static_cast<std::uint8_t>(v | (b ? bit : 0)), bit = static_cast<std::uint8_t>(bit << 1);
    u8(v);
  }
  void text(std::string_view s) {  // u16 length (at most 65534 bytes kept), bytes
    const std::size_t n = std::min<std::size_t>(s.size(), kCocoName - 1);
    u16(static_cast<std::uint16_t>(n));
    raw(reinterpret_cast<const std::uint8_t*>(s.data()), n);
  }
  void raw(const std::uint8_t* data, std::size_t n) { out_.insert(out_.end(), data, data + n); }
  std::vector<std::uint8_t> take() { return std::move(out_); }

 private:
  ByteWriter at(std::size_t n) {
    out_.resize(out_.size() + n);
    return ByteWriter(out_.data() + out_.size() - n);
  }
  std::vector<std::uint8_t> out_;
};

// Reads a payload; any read past its end makes done() throw.
class Decoder {
 public:
  Decoder(const std::vector<std::uint8_t>& payload, FlightRecordType type) : r_(payload.data(), payload.size()) {
    if (r_.u8() != static_cast<std::uint8_t>(type)) bad("unexpected record type");
  }
  std::uint8_t u8() { return r_.u8(); }
  std::uint16_t u16() { return r_.u16(); }
  std::int32_t i32() { return static_cast<std::int32_t>(r_.u32()); }
  float f32() { return r_.f32(); }
  double f64() { return r_.f64(); }
  std::string text() { return text(u16()); }
  std::string text(std::size_t n) {
    const std::uint8_t* p = r_.bytes(n);
    return p ? std::string(reinterpret_cast<const char*>(p), n) : std::string();
  }
  std::vector<std::uint8_t> rest() {
    const std::size_t n = r_.remaining();
    const std::uint8_t* p = r_.bytes(n);
    return std::vector<std::uint8_t>(p, p + n);
  }
  void check(bool ok, const char* what) {
    if (!ok || !r_.ok()) bad(what);
  }
  void done() {
    if (!r_.ok()) bad("shorter than its contents");
    if (r_.remaining() != 0) bad(std::to_string(r_.remaining()) + " bytes left over");
  }

 private:
  ByteReader r_;
};

void put(Encoder& e, const std::vector<Detection>& detections) {
  e.u16(static_cast<std::uint16_t>(std::min<std::size_t>(detections.size(), 0xFFFF)));
  for (std::size_t i = 0; i < detections.size() && i < 0xFFFF; ++i) {
    const Detection& d = detections[i];
    e.i32(d.class_id);
    for (const float v : {d.box.x1, d.box.y1, d.box.x2, d.box.y2, d.confidence}) e.f32(v);
    if (d.class_name == coco_class_name(d.class_id))
      e.u16(kCocoName);
    else
      e.text(d.class_name);
  }
}

std::vector<Detection> get_detections(Decoder& d) {
  std::vector<Detection> out(d.u16());
  for (Detection& o : out) {
    o.class_id = d.i32();
    o.box = {d.f32(), d.f32(), d.f32(), d.f32()};
    o.confidence = d.f32();
    const std::uint16_t n = d.u16();
    o.class_name = n == kCocoName ? std::string(coco_class_name(o.class_id)) : d.text(n);
    d.check(true, "a detection is cut short");
  }
  return out;
}

void put(Encoder& e, const std::optional<Pose>& pose) {
  if (pose)
    for (const double v : {pose->x, pose->y, pose->z, pose->yaw}) e.f64(v);
}
std::optional<Pose> get_pose(Decoder& d, bool present) {
  if (!present) return std::nullopt;
  return Pose{d.f64(), d.f64(), d.f64(), d.f64()};
}
void put(Encoder& e, const std::optional<double>& v) {
  if (v) e.f64(*v);
}
std::optional<double> get_value(Decoder& d, bool present) {
  return present ? std::optional<double>(d.f64()) : std::nullopt;
}
bool bit(std::uint8_t flags, int n) { return (flags >> n) & 1; }

void put(Encoder& e, const Keyframe& k) {
  e.f64(k.timestamp_s);
  e.flag_bits(
      {k.T_world_body.has_value(), k.heading_rad.has_value(), k.altitude_m.has_value(), k.odometer_m.has_value()});
  put(e, k.T_world_body), put(e, k.heading_rad), put(e, k.altitude_m), put(e, k.odometer_m);
  put(e, k.scene.objects);
}
Keyframe get_keyframe(Decoder& d) {
  Keyframe k;
  k.timestamp_s = d.f64();
  const std::uint8_t flags = d.u8();
  k.T_world_body = get_pose(d, bit(flags, 0));
  k.heading_rad = get_value(d, bit(flags, 1));
  k.altitude_m = get_value(d, bit(flags, 2));
  k.odometer_m = get_value(d, bit(flags, 3));
  k.scene.objects = get_detections(d);
  return k;
}

void put(Encoder& e, const VehicleState& v) {
  e.flag_bits({v.T_world_body.has_value(), v.heading_rad.has_value(), v.altitude_m.has_value(), v.v_world.has_value()});
  put(e, v.T_world_body), put(e, v.heading_rad), put(e, v.altitude_m);
  if (v.v_world) e.f64(v.v_world->x), e.f64(v.v_world->y);
}
VehicleState get_vehicle(Decoder& d) {
  VehicleState v;
  const std::uint8_t flags = d.u8();
  v.T_world_body = get_pose(d, bit(flags, 0));
  v.heading_rad = get_value(d, bit(flags, 1));
  v.altitude_m = get_value(d, bit(flags, 2));
  if (bit(flags, 3)) v.v_world = WorldVelocity{d.f64(), d.f64()};
  return v;
}

void put(Encoder& e, const VelocityCommand& c) {
  for (const double v : {c.forward, c.lateral, c.vertical, c.yaw_rate}) e.f64(v);
}
VelocityCommand get_command(Decoder& d) { return {d.f64(), d.f64(), d.f64(), d.f64()}; }

MissionState get_state(Decoder& d) {
  const int s = d.u8();
  d.check(s <= kLastState, "an unknown mission state");
  return static_cast<MissionState>(s);
}

void put(Encoder& e, const MatchResult& m) {
  e.flag_bits({m.localized, m.prior_applied, m.local});
  e.i32(m.index.value);
  for (const double v : {m.velocity, m.score, m.sequence_score, m.margin}) e.f64(v);
  e.i32(m.observations);
}
MatchResult get_match(Decoder& d) {
  MatchResult m;
  const std::uint8_t flags = d.u8();
  m.localized = bit(flags, 0), m.prior_applied = bit(flags, 1), m.local = bit(flags, 2);
  m.index.value = d.i32();
  m.velocity = d.f64(), m.score = d.f64(), m.sequence_score = d.f64(), m.margin = d.f64();
  m.observations = d.i32();
  return m;
}

void put(Encoder& e, const ControlOutput& c) {
  put(e, c.command);
  for (const double v : {c.theta_funnel, c.theta_virtual, c.theta_total, c.vertical_error, c.lateral.right_m}) e.f64(v);
  e.flag_bits({c.lateral.valid, c.localized});
  e.i32(c.lateral.objects), e.i32(c.funnel_keyframes);
  e.u16(static_cast<std::uint16_t>(std::min<std::size_t>(c.explanation.size(), 0xFFFF)));
  for (std::size_t i = 0; i < c.explanation.size() && i < 0xFFFF; ++i) {
    const ObjectContribution& o = c.explanation[i];
    e.i32(o.current), e.i32(o.keyframe), e.i32(o.taught);
    e.f64(o.theta), e.f64(o.vertical), e.f64(o.offset);
  }
}
ControlOutput get_control(Decoder& d) {
  ControlOutput c;
  c.command = get_command(d);
  c.theta_funnel = d.f64(), c.theta_virtual = d.f64(), c.theta_total = d.f64(), c.vertical_error = d.f64();
  c.lateral.right_m = d.f64();
  const std::uint8_t flags = d.u8();
  c.lateral.valid = bit(flags, 0), c.localized = bit(flags, 1);
  c.lateral.objects = d.i32(), c.funnel_keyframes = d.i32();
  c.explanation.resize(d.u16());
  for (ObjectContribution& o : c.explanation) {
    o.current = d.i32(), o.keyframe = d.i32(), o.taught = d.i32();
    o.theta = d.f64(), o.vertical = d.f64(), o.offset = d.f64();
    d.check(true, "an explanation is cut short");
  }
  return c;
}

void put(Encoder& e, const RepeatStep& r) {
  e.u8(static_cast<std::uint8_t>(r.state));
  e.flag_bits({r.observation, r.localized, r.keyframe.has_value(), r.match.has_value(), r.end_scale.has_value()});
  put(e, r.command);
  if (r.keyframe) e.i32(r.keyframe->value);
  if (r.match) put(e, *r.match);
  put(e, r.end_scale);
  e.text(r.event);
  put(e, r.control);
}
RepeatStep get_repeat(Decoder& d) {
  RepeatStep r;
  r.state = get_state(d);
  const std::uint8_t flags = d.u8();
  r.observation = bit(flags, 0), r.localized = bit(flags, 1);
  r.command = get_command(d);
  if (bit(flags, 2)) r.keyframe = KeyframeIndex{d.i32()};
  if (bit(flags, 3)) r.match = get_match(d);
  r.end_scale = get_value(d, bit(flags, 4));
  r.event = d.text();
  r.control = get_control(d);
  return r;
}

// Cells as bytes 0..255 (v * 255 rounded); a zero byte is followed by how many zeros it stands
// for (1..255): outside the rows the search read the window is zeros.
void put_cells(Encoder& e, const std::vector<float>& values) {
  for (std::size_t i = 0; i < values.size();) {
    const auto q = static_cast<std::uint8_t>(std::lround(std::clamp(values[i], 0.0f, 1.0f) * 255));
    if (q != 0) {
      e.u8(q), ++i;
      continue;
    }
    std::size_t run = 0;
    while (i < values.size() && run < 255 && std::lround(std::clamp(values[i], 0.0f, 1.0f) * 255) == 0) ++i, ++run;
    e.u8(0), e.u8(static_cast<std::uint8_t>(run));
  }
}
std::vector<float> get_cells(Decoder& d, std::size_t n) {
  std::vector<float> out;
  out.reserve(n);
  while (out.size() < n) {
    const std::uint8_t q = d.u8();
    d.check(true, "a heatmap's cells are cut short");
    if (q != 0) {
      out.push_back(float(q) / 255.0f);
      continue;
    }
    const std::uint8_t run = d.u8();
    d.check(run > 0 && out.size() + run <= n, "a heatmap's run of zeros is empty or runs past its cells");
    out.insert(out.end(), run, 0.0f);
  }
  return out;
}

void put_heatmap_time(Encoder& e, const FlightHeatmap& h) {
  e.i32(static_cast<std::int32_t>(h.tick));
  e.f64(h.t_s);
}
std::pair<std::int64_t, double> get_heatmap_time(Decoder& d) {
  const std::int64_t tick = d.i32();
  const double t_s = d.f64();
  d.check(tick >= 0, "a heatmap record names a negative tick");
  return {tick, t_s};
}

std::vector<std::uint8_t> json_payload(FlightRecordType type, const nlohmann::json& j) {
  Encoder e(type);
  const std::string text = j.dump();
  e.raw(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  return e.take();
}

nlohmann::json json_of(const std::vector<std::uint8_t>& payload, FlightRecordType type) {
  Decoder d(payload, type);
  const std::vector<std::uint8_t> text = d.rest();
  nlohmann::json j = nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
  if (!j.is_object()) bad("its JSON does not parse to an object");
  return j;
}

std::string string_at(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_string()) bad(std::string("the key \"") + key + "\" is missing or not a string");
  return it->get<std::string>();
}

}  // namespace

std::vector<std::uint8_t> flight_file_header() {
  std::vector<std::uint8_t> out(16, 0);
  std::copy(std::begin(kFlightFileMagic), std::end(kFlightFileMagic), out.begin());
  ByteWriter(out.data() + 8).u32(kFlightFileVersion);
  return out;
}

std::vector<std::uint8_t> framed(const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> out(kRecordHeaderSize + payload.size());
  ByteWriter w(out.data());
  w.u32(static_cast<std::uint32_t>(payload.size()));
  w.u32(crc32(payload.data(), payload.size()));
  std::copy(payload.begin(), payload.end(), out.begin() + kRecordHeaderSize);
  return out;
}

std::vector<std::uint8_t> encode_header(const FlightHeader& header) {
  return json_payload(FlightRecordType::header, to_json(header));
}

std::vector<std::uint8_t> encode_route_keyframe(const Keyframe& keyframe) {
  Encoder e(FlightRecordType::keyframe);
  put(e, keyframe);
  return e.take();
}

std::vector<std::uint8_t> encode_tick(const FlightTick& tick) {
  Encoder e(FlightRecordType::tick);
  e.i32(static_cast<std::int32_t>(tick.index));
  e.f64(tick.t_s);
  put(e, tick.detections);
  put(e, tick.vehicle);
  const Mission::Step& s = tick.step;
  e.u8(static_cast<std::uint8_t>(s.state));
  put(e, s.command);
  e.flag_bits({s.keyframe.has_value(), s.repeat.has_value()});
  if (s.keyframe) put(e, *s.keyframe);
  if (s.repeat) put(e, *s.repeat);
  return e.take();
}

std::vector<std::uint8_t> encode_image(double t_s, const std::vector<std::uint8_t>& jpeg) {
  Encoder e(FlightRecordType::image);
  e.f64(t_s);
  e.raw(jpeg.data(), jpeg.size());
  return e.take();
}

std::vector<std::uint8_t> encode_end(const FlightEnd& end) {
  return json_payload(FlightRecordType::end,
                      {{"outcome", end.outcome}, {"reason", end.reason}, {"ended_utc", end.ended_utc}});
}

std::vector<std::uint8_t> encode_heatmap(const FlightHeatmap& heatmap) {
  const HeatmapWindow& w = heatmap.window;
  if (w.rows < 0 || w.cols < 0 || w.rows > kMaxHeatmapSide || w.cols > kMaxHeatmapSide ||
      w.values.size() != std::size_t(w.rows) * std::size_t(w.cols))
    throw std::invalid_argument("a heatmap of " + std::to_string(w.rows) + " x " + std::to_string(w.cols) +
                                " cells with " + std::to_string(w.values.size()) + " values cannot be recorded");
  Encoder e(FlightRecordType::heatmap);
  put_heatmap_time(e, heatmap);
  e.i32(heatmap.route_size), e.i32(w.first_keyframe), e.i32(w.bin);
  e.u16(static_cast<std::uint16_t>(w.rows)), e.u16(static_cast<std::uint16_t>(w.cols));
  e.flag_bits({w.best.has_value(), w.prior.active});
  if (w.best) put(e, *w.best);
  if (w.prior.active) e.f64(w.prior.center), e.f64(w.prior.sigma);
  put_cells(e, w.values);
  return e.take();
}

FlightHeader decode_header(const std::vector<std::uint8_t>& payload) {
  return flight_header_from_json(json_of(payload, FlightRecordType::header));
}

Keyframe decode_route_keyframe(const std::vector<std::uint8_t>& payload) {
  Decoder d(payload, FlightRecordType::keyframe);
  Keyframe k = get_keyframe(d);
  d.done();
  return k;
}

FlightTick decode_tick(const std::vector<std::uint8_t>& payload) {
  Decoder d(payload, FlightRecordType::tick);
  FlightTick t;
  t.index = d.i32();
  t.t_s = d.f64();
  t.detections = get_detections(d);
  t.vehicle = get_vehicle(d);
  t.step.state = get_state(d);
  t.step.command = get_command(d);
  const std::uint8_t flags = d.u8();
  if (bit(flags, 0)) t.step.keyframe = get_keyframe(d);
  if (bit(flags, 1)) t.step.repeat = get_repeat(d);
  d.done();
  return t;
}

double decode_image_time(const std::vector<std::uint8_t>& payload) {
  Decoder d(payload, FlightRecordType::image);
  const double t = d.f64();
  d.check(true, "an image record is cut short");
  return t;
}

std::vector<std::uint8_t> decode_image_jpeg(const std::vector<std::uint8_t>& payload) {
  Decoder d(payload, FlightRecordType::image);
  d.f64();
  d.check(true, "an image record is cut short");
  return d.rest();
}

FlightEnd decode_end(const std::vector<std::uint8_t>& payload) {
  const nlohmann::json j = json_of(payload, FlightRecordType::end);
  return {string_at(j, "outcome"), string_at(j, "reason"), string_at(j, "ended_utc")};
}

FlightHeatmap decode_heatmap(const std::vector<std::uint8_t>& payload) {
  Decoder d(payload, FlightRecordType::heatmap);
  FlightHeatmap h;
  std::tie(h.tick, h.t_s) = get_heatmap_time(d);
  HeatmapWindow& w = h.window;
  h.route_size = d.i32(), w.first_keyframe = d.i32(), w.bin = d.i32();
  w.rows = d.u16(), w.cols = d.u16();
  d.check(w.bin >= 1 && w.rows <= kMaxHeatmapSide && w.cols <= kMaxHeatmapSide, "a heatmap's shape is impossible");
  const std::uint8_t flags = d.u8();
  if (bit(flags, 0)) w.best = get_match(d);
  w.prior.active = bit(flags, 1);
  if (w.prior.active) w.prior.center = d.f64(), w.prior.sigma = d.f64();
  w.values = get_cells(d, std::size_t(w.rows) * std::size_t(w.cols));
  d.done();
  return h;
}

std::pair<std::int64_t, double> decode_heatmap_time(const std::vector<std::uint8_t>& payload) {
  Decoder d(payload, FlightRecordType::heatmap);
  return get_heatmap_time(d);
}

}  // namespace semvtr::detail
