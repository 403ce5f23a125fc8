#pragma once
// manifest.json <-> RouteManifest. The file carries "format": "semvtr-route" so foreign JSON is
// recognised, and "format_version" so a newer store's files are refused rather than misread.

#include <string>

#include <nlohmann/json.hpp>

#include "semvtr/storage/route_store.hpp"

namespace semvtr::detail {

inline constexpr const char* kManifestFormat = "semvtr-route";
inline constexpr int kManifestFormatVersion = 1;

nlohmann::json manifest_to_json(const RouteManifest& manifest);
// Throws StoreError(corrupt) naming `file_name` and the problem: bad JSON, a foreign format, an
// unsupported format_version, a missing key or a key of the wrong type.
RouteManifest manifest_from_text(const std::string& text, const std::string& file_name);

}  // namespace semvtr::detail
