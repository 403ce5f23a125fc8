#pragma once
// The world files compiled into the library (generated from drone/worlds/ by CMake).

#include <span>
#include <string_view>

namespace semvtr::detail {

struct BuiltinWorldText {
  std::string_view name;  // file name without ".json"
  std::string_view json;  // the file's text
};

std::span<const BuiltinWorldText> builtin_world_texts();

}  // namespace semvtr::detail
