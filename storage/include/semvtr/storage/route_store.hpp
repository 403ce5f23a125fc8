#pragma once
// Flat-file route store: one folder per route under a data directory.
//
//   DATA/routes/<id>/manifest.json    format version, name, created time, keyframe count,
//                                     camera size, the configuration used (atomic updates)
//   DATA/routes/<id>/keyframes.bin    append-only records, each with a length and a CRC32
//   DATA/routes/<id>/thumbs/<k>.jpg   optional JPEG thumbnail per keyframe
//
// A crash mid-write loses at most the record being written; loading a torn file keeps every
// whole record and reports the torn tail. Errors name the file and what is wrong.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "semvtr/core/types.hpp"

namespace semvtr {

// A route id: 1..64 characters of [A-Za-z0-9_.-], not starting with '.'.
bool is_valid_route_id(const std::string& id);

// Thrown for a bad route id, a missing route, or a corrupt or foreign file.
struct StoreError : std::runtime_error {
  enum class Kind { bad_id, not_found, already_exists, corrupt, io };
  StoreError(Kind kind, const std::string& message) : std::runtime_error(message), kind(kind) {}
  Kind kind;
};

struct RouteManifest {
  int format_version = 1;
  std::string id;
  std::string name;                // display name, free text (rename changes only this)
  std::string created_utc;         // ISO 8601
  std::int64_t keyframe_count = 0;
  CameraSize camera;
  nlohmann::json config = nlohmann::json::object();  // the configuration taught with
  nlohmann::json metadata = nlohmann::json::object(); // free: world name, path length, ...
};

struct LoadedRoute {
  RouteManifest manifest;
  Route route;
  // Set when the keyframe file ended in a torn or corrupt record: what was dropped and why.
  std::optional<std::string> torn_tail;
};

// Appends keyframes to a route being taught. Each append is written and flushed at once.
class RouteWriter {
 public:
  virtual ~RouteWriter() = default;
  virtual void append(const Keyframe& keyframe, const std::vector<std::uint8_t>& jpeg_thumbnail = {}) = 0;
  virtual std::int64_t count() const = 0;
  // Writes the final manifest (keyframe count, metadata) atomically.
  virtual RouteManifest finish(const nlohmann::json& metadata = nlohmann::json::object()) = 0;
};

class RouteStore {
 public:
  // Creates DATA/routes if missing. Throws StoreError(io) when the directory cannot be used.
  explicit RouteStore(std::filesystem::path data_dir);

  std::vector<RouteManifest> list() const;  // sorted by creation time; corrupt entries skipped
  bool exists(const std::string& id) const;
  LoadedRoute load(const std::string& id) const;
  RouteManifest manifest(const std::string& id) const;
  // Starts a new route; throws already_exists if the id is taken.
  std::unique_ptr<RouteWriter> create(const std::string& id, const std::string& name,
                                      CameraSize camera, const nlohmann::json& config);
  // Saves a whole route at once (e.g. built offline).
  RouteManifest save(const std::string& id, const Route& route, const nlohmann::json& config,
                     const nlohmann::json& metadata = nlohmann::json::object());
  RouteManifest rename(const std::string& id, const std::string& new_name);
  void remove(const std::string& id);
  // The JPEG thumbnail of keyframe k, if one was stored.
  std::optional<std::vector<std::uint8_t>> thumbnail(const std::string& id, std::int64_t k) const;
  // A fresh unique id derived from a display name ("Lab loop 2" -> "lab-loop-2", "-2"...).
  std::string make_id(const std::string& name) const;

  const std::filesystem::path& data_dir() const { return data_dir_; }

 private:
  std::filesystem::path data_dir_;
};

// The on-disk keyframe record codec (exposed for tests and benchmarks).
std::vector<std::uint8_t> encode_keyframe(const Keyframe& keyframe);
// Throws StoreError(corrupt) with a message saying what is wrong.
Keyframe decode_keyframe(const std::uint8_t* data, std::size_t size);
std::uint32_t crc32(const std::uint8_t* data, std::size_t size);

}  // namespace semvtr
