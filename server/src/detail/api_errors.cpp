#include "detail/api_errors.hpp"

namespace semvtr::server::detail {

void fail(int status, std::string code, std::string message) {
  throw ApiError{status, std::move(code), std::move(message)};
}

ApiError http_error(const MissionError& e) {
  switch (e.kind) {
    case MissionError::Kind::invalid:
      return {400, "bad_request", e.what()};
    case MissionError::Kind::not_found:
      return {404, "not_found", e.what()};
    case MissionError::Kind::conflict:
      return {409, "conflict", e.what()};
    case MissionError::Kind::unavailable:
      return {503, "unavailable", e.what()};
  }
  return {500, "internal", e.what()};
}

ApiError http_error(const StoreError& e) {
  switch (e.kind) {
    case StoreError::Kind::bad_id:
      return {400, "bad_request", e.what()};
    case StoreError::Kind::not_found:
      return {404, "not_found", e.what()};
    case StoreError::Kind::already_exists:
    case StoreError::Kind::in_use:  // a flight being recorded
      return {409, "conflict", e.what()};
    default:
      return {500, "internal", e.what()};
  }
}

}  // namespace semvtr::server::detail
