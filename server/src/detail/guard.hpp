#pragma once
// The boundary that session handlers and io threads run behind: an exception ends the piece of
// work that threw and is logged saying what was being done; it never reaches std::terminate.

#include <optional>
#include <string>
#include <string_view>

namespace semvtr::server::detail {

// What the exception being handled says; call only inside a catch block.
std::string current_exception_text();
// "semvtr serve: <where>: <what>" on stderr.
void log_exception(std::string_view where, std::string_view what);

// Runs f(); when it throws, logs the exception with `where` and returns what it said.
template <class F> std::optional<std::string> guarded(std::string_view where, F&& f) {
  try {
    f();
  } catch (...) {
    std::string what = current_exception_text();
    log_exception(where, what);
    return what;
  }
  return std::nullopt;
}

}  // namespace semvtr::server::detail
