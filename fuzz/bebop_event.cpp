// ARCommands payloads (command.hpp) as events (events.hpp): apply_event never throws anything
// but DecodeError and never puts a non-finite number into the drone's state; a payload of a
// known message re-encodes, argument by argument, into the same bytes.

#include <cmath>

#include "fuzz_support.hpp"
#include "semvtr/drone/bebop/events.hpp"

namespace {

using namespace semvtr::bebop;

// Reads one argument of XML type `type` and writes it back.
void copy_argument(std::string_view type, CommandReader& r, CommandWriter& w) {
  if (type == "u8")
    w.u8(r.u8());
  else if (type == "i8")
    w.i8(r.i8());
  else if (type == "u16")
    w.u16(r.u16());
  else if (type == "i16")
    w.i16(r.i16());
  else if (type == "u32")
    w.u32(r.u32());
  else if (type == "i32" || type == "enum")
    w.i32(r.i32());
  else if (type == "u64")
    w.u64(r.u64());
  else if (type == "float")
    w.f32(r.f32());
  else if (type == "double")
    w.f64(r.f64());
  else if (type == "string")
    w.string(r.string());
  else
    semvtr::fuzz::broken("an argument type the table should not have", __FILE__, __LINE__);
}

const MessageSpec* spec_of(CommandId id) {
  for (const MessageSpec& m : message_table())
    if (m.id == id) return &m;
  return nullptr;
}

void check_reencodes(std::span<const std::uint8_t> payload) {
  auto reader = CommandReader::open(payload);
  if (!reader) return;
  const MessageSpec* spec = spec_of(reader->id());
  if (!spec) return;
  CommandWriter writer(reader->id());
  try {
    for (std::string_view args = spec->args; !args.empty();) {
      const auto space = std::min(args.find(' '), args.size());
      copy_argument(args.substr(0, space), *reader, writer);
      args.remove_prefix(std::min(space + 1, args.size()));
    }
  } catch (const DecodeError&) {
    return;  // shorter than its definition
  }
  const Bytes again = writer.take();
  FUZZ_CHECK(again.size() + reader->remaining() == payload.size());
  FUZZ_CHECK(std::equal(again.begin(), again.end(), payload.begin()));
}

bool finite(const SettingRange& s) { return std::isfinite(s.current) && std::isfinite(s.min) && std::isfinite(s.max); }

void check_finite(const DroneState& s) {
  const semvtr::Telemetry& t = s.telemetry;
  FUZZ_CHECK(!t.battery_percent || std::isfinite(*t.battery_percent));
  for (double v : {t.roll_rad, t.pitch_rad, t.yaw_rad, t.speed_x_mps, t.speed_y_mps, t.speed_z_mps, t.altitude_m})
    FUZZ_CHECK(std::isfinite(v));
  FUZZ_CHECK(std::abs(t.yaw_rad) <= 3.1416);
  for (const auto& range : {s.max_tilt_deg, s.max_vertical_speed_mps, s.max_rotation_speed_dps})
    FUZZ_CHECK(!range || finite(*range));
  FUZZ_CHECK(!s.camera_hfov_deg || std::isfinite(*s.camera_hfov_deg));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  semvtr::fuzz::Input in(data, size);
  DroneState state;
  // Several events in a row, as the link applies them to one state.
  while (!in.empty()) {
    const auto payload = in.chunk();
    check_reencodes(payload);
    try {
      apply_event(payload, state);
    } catch (const DecodeError&) {
    }
    check_finite(state);
  }
  return 0;
}
