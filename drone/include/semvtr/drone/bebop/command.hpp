#pragma once
// ARCommands encoding, the payload of ARNetworkAL data frames (fact sheet §8): project id (u8),
// class id (u8), command id (u16 LE), then the arguments in XML order, little-endian, no padding.
// Strings are NUL-terminated; enums are i32.

#include <compare>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include "semvtr/drone/bebop/frame.hpp"

namespace semvtr::bebop {

struct CommandId {
  std::uint8_t project = 0;  // common = 0, ardrone3 = 1
  std::uint8_t klass = 0;
  std::uint16_t id = 0;
  auto operator<=>(const CommandId&) const = default;
};
std::string to_string(CommandId id);  // "(1,4,1)"

// Builds one command: the id, then each argument appended in order.
class CommandWriter {
 public:
  explicit CommandWriter(CommandId id);
  CommandWriter& u8(std::uint8_t v);
  CommandWriter& i8(std::int8_t v);
  CommandWriter& u16(std::uint16_t v);
  CommandWriter& i16(std::int16_t v);
  CommandWriter& u32(std::uint32_t v);
  CommandWriter& i32(std::int32_t v);
  CommandWriter& u64(std::uint64_t v);
  CommandWriter& f32(float v);
  CommandWriter& f64(double v);
  CommandWriter& enumeration(std::int32_t v) { return i32(v); }
  CommandWriter& string(std::string_view v);
  Bytes take() { return std::move(bytes_); }

 private:
  void little_endian(std::uint64_t v, int bytes);
  Bytes bytes_;
};

// Thrown when a command's arguments are shorter than its definition.
struct DecodeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Reads one command's arguments in order; each read throws DecodeError past the end.
class CommandReader {
 public:
  // Empty when the payload is shorter than the 4-byte command header.
  static std::optional<CommandReader> open(std::span<const std::uint8_t> payload);
  CommandId id() const { return id_; }
  std::uint8_t u8();
  std::int8_t i8();
  std::uint16_t u16();
  std::int16_t i16();
  std::uint32_t u32();
  std::int32_t i32();
  std::uint64_t u64();
  float f32();
  double f64();
  std::int32_t enumeration() { return i32(); }
  std::string string();
  std::size_t remaining() const { return args_.size() - at_; }

 private:
  CommandReader(CommandId id, std::span<const std::uint8_t> args) : id_(id), args_(args) {}
  std::uint64_t little_endian(int bytes);
  CommandId id_;
  std::span<const std::uint8_t> args_;
  std::size_t at_ = 0;
};

}  // namespace semvtr::bebop
