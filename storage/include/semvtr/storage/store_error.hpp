#pragma once
// The one exception type of the route store; its message names the file and what is wrong.

#include <stdexcept>
#include <string>

namespace semvtr {

// Thrown for a bad route id, a missing route, a corrupt or foreign file, or a busy data directory.
struct StoreError : std::runtime_error {
  enum class Kind {
    bad_id,          // the id breaks the rules of is_valid_route_id
    not_found,       // no route with that id
    already_exists,  // create/save with an id that is taken
    corrupt,         // a foreign or damaged file (manifest, keyframe file header, record)
    io,              // the operating system refused (permissions, disk full, ...)
    in_use,          // the data directory is locked by another process (DataDirLock)
  };
  StoreError(Kind kind, const std::string& message) : std::runtime_error(message), kind(kind) {}
  Kind kind;
};

}  // namespace semvtr
