#include "detail/guard.hpp"

#include <exception>
#include <iostream>

namespace semvtr::server::detail {

std::string current_exception_text() {
  try {
    throw;
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an exception that is not a std::exception";
  }
}

void log_exception(std::string_view where, std::string_view what) {
  std::cerr << "semvtr serve: " << where << ": " << what << "\n";
}

}  // namespace semvtr::server::detail
