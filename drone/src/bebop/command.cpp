#include "semvtr/drone/bebop/command.hpp"

#include <bit>
#include <cstring>

namespace semvtr::bebop {

std::string to_string(CommandId id) {
  return "(" + std::to_string(id.project) + "," + std::to_string(id.klass) + "," + std::to_string(id.id) + ")";
}

CommandWriter::CommandWriter(CommandId id) {
  bytes_.reserve(16);
  u8(id.project).u8(id.klass).u16(id.id);
}

void CommandWriter::little_endian(std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

CommandWriter& CommandWriter::u8(std::uint8_t v) { return little_endian(v, 1), *this; }
CommandWriter& CommandWriter::i8(std::int8_t v) { return u8(static_cast<std::uint8_t>(v)); }
CommandWriter& CommandWriter::u16(std::uint16_t v) { return little_endian(v, 2), *this; }
CommandWriter& CommandWriter::i16(std::int16_t v) { return u16(static_cast<std::uint16_t>(v)); }
CommandWriter& CommandWriter::u32(std::uint32_t v) { return little_endian(v, 4), *this; }
CommandWriter& CommandWriter::i32(std::int32_t v) { return u32(static_cast<std::uint32_t>(v)); }
CommandWriter& CommandWriter::u64(std::uint64_t v) { return little_endian(v, 8), *this; }
CommandWriter& CommandWriter::f32(float v) { return u32(std::bit_cast<std::uint32_t>(v)); }
CommandWriter& CommandWriter::f64(double v) { return u64(std::bit_cast<std::uint64_t>(v)); }

CommandWriter& CommandWriter::string(std::string_view v) {
  bytes_.insert(bytes_.end(), v.begin(), v.end());
  bytes_.push_back(0);
  return *this;
}

std::optional<CommandReader> CommandReader::open(std::span<const std::uint8_t> payload) {
  if (payload.size() < 4) return std::nullopt;
  const CommandId id{payload[0], payload[1], static_cast<std::uint16_t>(payload[2] | payload[3] << 8)};
  return CommandReader(id, payload.subspan(4));
}

std::uint64_t CommandReader::little_endian(int bytes) {
  if (remaining() < static_cast<std::size_t>(bytes))
    throw DecodeError("command " + to_string(id_) + " is shorter than its arguments");
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= std::uint64_t{args_[at_++]} << (8 * i);
  return v;
}

std::uint8_t CommandReader::u8() { return static_cast<std::uint8_t>(little_endian(1)); }
std::int8_t CommandReader::i8() { return static_cast<std::int8_t>(u8()); }
std::uint16_t CommandReader::u16() { return static_cast<std::uint16_t>(little_endian(2)); }
std::int16_t CommandReader::i16() { return static_cast<std::int16_t>(u16()); }
std::uint32_t CommandReader::u32() { return static_cast<std::uint32_t>(little_endian(4)); }
std::int32_t CommandReader::i32() { return static_cast<std::int32_t>(u32()); }
std::uint64_t CommandReader::u64() { return little_endian(8); }
float CommandReader::f32() { return std::bit_cast<float>(u32()); }
double CommandReader::f64() { return std::bit_cast<double>(u64()); }

std::string CommandReader::string() {
  const auto* begin = args_.data() + at_;
  const auto* nul = static_cast<const std::uint8_t*>(std::memchr(begin, 0, remaining()));
  if (!nul) throw DecodeError("command " + to_string(id_) + " has an unterminated string");
  std::string s(begin, nul);
  at_ += s.size() + 1;
  return s;
}

}  // namespace semvtr::bebop
