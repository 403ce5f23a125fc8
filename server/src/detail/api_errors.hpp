#pragma once
// The API's refusals: what a handler throws, and the one mapping of the server's domain errors
// (MissionError, StoreError) to HTTP statuses and error codes, for REST and stream answers.

#include <string>

#include "semvtr/server/pipeline.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr::server::detail {

struct ApiError {
  int status;
  std::string code, message;  // docs/api.md's error code, and words the user can act on
};

[[noreturn]] void fail(int status, std::string code, std::string message);

ApiError http_error(const MissionError& error);
ApiError http_error(const StoreError& error);

}  // namespace semvtr::server::detail
