#include "detail/manifest_json.hpp"

#include <limits>

namespace semvtr::detail {
namespace {

using nlohmann::json;

constexpr std::int64_t kMaxCameraPx = 65535;

[[noreturn]] void corrupt(const std::string& file_name, const std::string& what) {
  throw StoreError(StoreError::Kind::corrupt, file_name + ": " + what);
}

// `key` is a path like "camera.width_px" for messages; `name` is its last part.
const json& require(const json& j, const std::string& key, json::value_t type, const std::string& file_name) {
  const std::string name = key.substr(key.rfind('.') + 1);
  const auto it = j.find(name);
  if (it == j.end()) corrupt(file_name, "missing key \"" + key + "\"");
  const bool numeric = type == json::value_t::number_integer;
  const bool type_ok = numeric ? it->is_number_integer() : it->type() == type;
  if (!type_ok) corrupt(file_name, "key \"" + key + "\" has the wrong type (" + it->type_name() + ")");
  return *it;
}

std::int64_t require_count(const json& j, const std::string& key, std::int64_t max, const std::string& file_name) {
  const json& v = require(j, key, json::value_t::number_integer, file_name);
  if (v.is_number_unsigned() ? v.get<std::uint64_t>() > static_cast<std::uint64_t>(max)
                             : v.get<std::int64_t>() < 0 || v.get<std::int64_t>() > max)
    corrupt(file_name, "key \"" + key + "\" is outside 0.." + std::to_string(max));
  return v.get<std::int64_t>();
}

json optional_object(const json& j, const char* key, const std::string& file_name) {
  const auto it = j.find(key);
  if (it == j.end()) return json::object();
  if (!it->is_object()) corrupt(file_name, std::string("key \"") + key + "\" must be an object");
  return *it;
}

void check_format(const json& j, const std::string& file_name) {
  if (!j.is_object()) corrupt(file_name, "not a route manifest (the JSON is not an object)");
  const auto format = j.find("format");
  if (format == j.end() || *format != kManifestFormat)
    corrupt(file_name, std::string("not a route manifest (\"format\" is not \"") + kManifestFormat + "\")");
  const json& version = require(j, "format_version", json::value_t::number_integer, file_name);
  if (version != kManifestFormatVersion)
    corrupt(file_name, "format_version " + version.dump() + " is not supported (this build reads " +
                           std::to_string(kManifestFormatVersion) + ")");
}

}  // namespace

nlohmann::json manifest_to_json(const RouteManifest& m) {
  return json{{"format", kManifestFormat},
              {"format_version", kManifestFormatVersion},
              {"id", m.id},
              {"name", m.name},
              {"created_utc", m.created_utc},
              {"keyframe_count", m.keyframe_count},
              {"complete", m.complete},
              {"camera", {{"width_px", m.camera.width_px}, {"height_px", m.camera.height_px}}},
              {"config", m.config},
              {"metadata", m.metadata}};
}

RouteManifest manifest_from_text(const std::string& text, const std::string& file_name) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // a syntax error, or a number beyond a double (406)
    corrupt(file_name, std::string("not valid JSON (") + e.what() + ")");
  }
  check_format(j, file_name);
  RouteManifest m;
  m.format_version = kManifestFormatVersion;
  m.id = require(j, "id", json::value_t::string, file_name).get<std::string>();
  m.name = require(j, "name", json::value_t::string, file_name).get<std::string>();
  m.created_utc = require(j, "created_utc", json::value_t::string, file_name).get<std::string>();
  m.keyframe_count = require_count(j, "keyframe_count", std::numeric_limits<std::int64_t>::max(), file_name);
  m.complete = require(j, "complete", json::value_t::boolean, file_name).get<bool>();
  const json& camera = require(j, "camera", json::value_t::object, file_name);
  m.camera.width_px = static_cast<int>(require_count(camera, "camera.width_px", kMaxCameraPx, file_name));
  m.camera.height_px = static_cast<int>(require_count(camera, "camera.height_px", kMaxCameraPx, file_name));
  m.config = optional_object(j, "config", file_name);
  m.metadata = optional_object(j, "metadata", file_name);
  return m;
}

}  // namespace semvtr::detail
