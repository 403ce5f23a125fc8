#pragma once
// Where a route's files live inside its folder, and reading/writing its manifest.

#include <cstdint>
#include <filesystem>
#include <string>

#include "semvtr/storage/route_store.hpp"

namespace semvtr::detail {

namespace fs = std::filesystem;

inline fs::path manifest_path(const fs::path& route_dir) { return route_dir / "manifest.json"; }
inline fs::path keyframes_path(const fs::path& route_dir) { return route_dir / "keyframes.bin"; }
inline fs::path thumbs_dir(const fs::path& route_dir) { return route_dir / "thumbs"; }
inline fs::path thumb_path(const fs::path& route_dir, std::int64_t k) {
  return thumbs_dir(route_dir) / (std::to_string(k) + ".jpg");
}

// Throws StoreError(bad_id) saying which rule the id breaks.
void check_route_id(const std::string& id);
// A lower-case ASCII slug of `name`, at most max_length characters, "route" when nothing is left.
std::string slug(const std::string& name, std::size_t max_length);
// Now, as ISO 8601 UTC with milliseconds.
std::string now_utc_iso();

// Throws not_found when the manifest is missing, corrupt when it cannot be used.
RouteManifest read_manifest(const fs::path& route_dir);
void write_manifest(const fs::path& route_dir, const RouteManifest& manifest);

}  // namespace semvtr::detail
