#include "detail/route_layout.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>

#include "detail/file_io.hpp"
#include "detail/manifest_json.hpp"

namespace semvtr::detail {

void check_route_id(const std::string& id) {
  if (is_valid_route_id(id)) return;
  std::string why = "use 1..64 characters of A-Z a-z 0-9 _ . - not starting with '.'";
  if (id.empty())
    why = "it is empty";
  else if (id.size() > kMaxRouteIdLength)
    why = "it is longer than 64 characters";
  else if (id.front() == '.')
    why = "it starts with '.'";
  else if (id.find("..") != std::string::npos)
    why = "it contains \"..\"";
  else if (id.find('/') != std::string::npos || id.find('\\') != std::string::npos)
    why = "it contains a slash";
  else
    why = "it contains a character outside A-Z a-z 0-9 _ . -";
  std::string shown = id.substr(0, 80);
  for (char& c : shown)
    if (static_cast<unsigned char>(c) < 0x20) c = '?';
  throw StoreError(StoreError::Kind::bad_id, "invalid route id \"" + shown + "\": " + why);
}

std::string now_utc_iso() {
  const auto now = std::chrono::system_clock::now();
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[64];
  std::snprintf(text, sizeof text, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms % 1000));
  return text;
}

RouteManifest read_manifest(const fs::path& route_dir) {
  const fs::path path = manifest_path(route_dir);
  const std::vector<std::uint8_t> bytes = read_file(path);
  return manifest_from_text(std::string(bytes.begin(), bytes.end()), path.string());
}

void write_manifest(const fs::path& route_dir, const RouteManifest& manifest) {
  write_file_atomic(manifest_path(route_dir),
                    manifest_to_json(manifest).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

}  // namespace semvtr::detail
