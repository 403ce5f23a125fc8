#pragma once
// Flat-file route store: one folder per route under a data directory.
//
//   DATA/routes/<id>/manifest.json    format, format version, id, name, created time, keyframe
//                                     count, complete flag, camera size, the configuration used,
//                                     free metadata (updated atomically: temp, fsync, rename)
//   DATA/routes/<id>/keyframes.bin    append-only records, each with a length and a CRC32
//                                     (format in keyframe_codec.hpp)
//   DATA/routes/<id>/thumbs/<k>.jpg   optional JPEG thumbnail per keyframe, k as written
//   DATA/routes/<id>/experiences/<e>.bin   a later repeat kept as an experience: the keyframe
//                                     format again, one record per taught keyframe in order
//                                     (an empty scene where the repeat matched none)
//   DATA/routes/<id>/experiences/<e>.json  its date, conditions and use (ExperienceInfo); both
//                                     written atomically, the .bin first: an experience exists
//                                     once its .json does
//   DATA/lock                         locked by the one process using DATA (data_dir_lock.hpp)
//
// A crash mid-write loses at most the record being written; loading a torn file keeps every
// whole record and reports the torn tail. A damaged record inside the file is skipped and
// reported; loading carries on at the next whole record that verifies. recover(), run once at
// start-up, finishes routes a crash left unfinished and sweeps leftovers. Errors name the file
// and what is wrong.
// Routes appear and disappear atomically: create/save build the folder under a hidden name and
// rename it into place; remove renames it away before deleting it.
// A RouteStore holds no state beyond its path: one per process or many, all see the same files,
// and its methods may be called from several threads. A RouteWriter belongs to one thread.
// Manifest updates (rename, finish, recover) are serialised per route by an flock(2) on the
// route folder, across threads and processes; a RouteWriter holds an flock on its keyframes.bin
// for its lifetime, so recover() never finishes a route that a live process is teaching.
// Every method taking an id throws StoreError(bad_id) for an id is_valid_route_id rejects,
// before touching the file system.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "semvtr/core/types.hpp"
#include "semvtr/storage/keyframe_codec.hpp"
#include "semvtr/storage/store_error.hpp"

namespace semvtr {
namespace detail {
class RecordNumbers;
}

inline constexpr std::size_t kMaxRouteIdLength = 64;

// A route id: 1..64 characters of [A-Za-z0-9_.-], not starting with '.', without "..".
bool is_valid_route_id(const std::string& id);

struct RouteManifest {
  int format_version = 1;
  std::string id;
  std::string name;         // display name, free text (rename changes only this)
  std::string created_utc;  // ISO 8601, UTC, milliseconds: "2026-12-12T15:02:52.123Z"
  std::int64_t keyframe_count = 0;
  bool complete = false;  // false until RouteWriter::finish (or save) wrote it
  CameraSize camera;
  nlohmann::json config = nlohmann::json::object();    // the configuration taught with
  nlohmann::json metadata = nlohmann::json::object();  // free: world name, path length, ...
};

// A stretch of keyframes.bin the loader skipped: no record in it verifies, a whole one follows.
struct DamagedRange {
  std::int64_t offset = 0;        // byte offset of the first skipped byte (the damaged record)
  std::int64_t size = 0;          // bytes skipped; loading resumed at offset + size
  std::int64_t first_record = 0;  // the number, as written, of the first record lost
  // Exact when the damaged record's length still holds (a flipped bit in its payload or CRC);
  // otherwise the skipped bytes over the mean size of the records that verify, at least 1.
  std::int64_t records_lost = 1;
  // "DATA/routes/x/keyframes.bin: record 3 at byte 409 fails its CRC check; 131 bytes skipped
  // (1 record lost), resynchronised at byte 540"
  std::string message;
};

struct LoadedRoute {
  RouteManifest manifest;  // keyframe_count corrected to the records actually loaded
  Route route;
  // Set when the keyframe file ended in a torn or corrupt record: what was dropped and why,
  // e.g. "DATA/routes/x/keyframes.bin: record 3 at byte 409 is truncated (...); 20 bytes dropped".
  std::optional<std::string> torn_tail;
  std::int64_t torn_offset = -1;  // byte offset in keyframes.bin of the first dropped byte
  // Damaged stretches skipped in the middle of the file, in file order. The keyframes after one
  // keep their order but move up: route.keyframes[k] is always the k-th record that verified,
  // and thumbnail(id, k) maps k to the thumbnail written with that record.
  std::vector<DamagedRange> damaged;
  // Non-fatal findings, e.g. the manifest's keyframe count differs from the records (the
  // records are trusted) or the route was never finished (teach interrupted).
  std::vector<std::string> warnings;
};

// Appends keyframes to a route being taught. Each append is written and flushed (fdatasync) at
// once. Destroyed without finish(), the route stays loadable with every appended keyframe and
// manifest.complete == false.
class RouteWriter {
 public:
  virtual ~RouteWriter() = default;
  // Writes the thumbnail (if any, must start with the JPEG SOI marker FF D8) and then the record.
  // Throws std::invalid_argument for a keyframe encode_keyframe rejects or bytes that are not a
  // JPEG, StoreError(io) when the write fails (the file is cut back to its last whole record).
  virtual void append(const Keyframe& keyframe, const std::vector<std::uint8_t>& jpeg_thumbnail = {}) = 0;
  virtual std::int64_t count() const = 0;
  // Writes the final manifest (keyframe count, complete, metadata merged in) atomically, keeping
  // a name changed by rename() meanwhile. Throws StoreError(not_found) if the route was removed.
  virtual RouteManifest finish(const nlohmann::json& metadata = nlohmann::json::object()) = 0;
};

// An experience kept beside a route (see Experience in core/types.hpp): its .json.
struct ExperienceInfo {
  std::string id;           // unique within the route, is_valid_route_id ("exp-20261222-150312-123")
  std::string created_utc;  // ISO 8601, UTC, milliseconds
  nlohmann::json conditions = nlohmann::json::object();  // free: world, lighting, flight id, ...
  std::int64_t keyframe_count = 0;                       // records in its .bin: the taught route's keyframes
  std::int64_t matched_keyframes = 0;                    // of them, with a scene (the repeat matched there)
  // Its use since it was kept (record_experience_use), read by prune_experiences.
  std::int64_t repeats = 0;  // repeats flown with it loaded
  std::int64_t wins = 0;     // observations it matched best (over the teach and the others)
};

// A route's experiences as the matcher reads them, the unusable ones left out.
struct LoadedExperiences {
  std::vector<Experience> experiences;  // in creation order; experiences[i].id == info[i].id
  std::vector<ExperienceInfo> info;
  // One message per experience skipped: its file is missing, torn, damaged, foreign, or holds
  // another number of records than the route has keyframes (naming the file and the problem).
  std::vector<std::string> problems;
};

// Which experiences prune_experiences deletes: the idle ones first, then the oldest over a
// count. Both rules are off at 0.
struct ExperiencePruning {
  // An experience loaded for at least this many repeats that never matched best is deleted:
  // the place no longer looks like it.
  std::int64_t max_idle_repeats = 5;
  // Beyond this many, the oldest are deleted.
  std::int64_t max_count = 10;
};

// What recover() did: one entry per route finished or folder swept, one message per problem it
// left alone.
struct RecoveryReport {
  std::vector<RouteManifest> completed;      // finished from their keyframe file; metadata "recovered"
  std::vector<std::filesystem::path> swept;  // leftover staging and trash folders, temp files
  std::vector<std::string> damaged;          // unreadable routes, damaged records, torn tails
  // One line per entry, for a log: "recovered route lab: the teach was interrupted ...".
  std::vector<std::string> lines() const;
};

class RouteStore {
 public:
  // Creates DATA/routes if missing. Throws StoreError(io) when the directory cannot be used.
  explicit RouteStore(std::filesystem::path data_dir);
  virtual ~RouteStore() = default;
  RouteStore(const RouteStore&) = default;
  RouteStore& operator=(const RouteStore&) = default;
  RouteStore(RouteStore&&) = default;
  RouteStore& operator=(RouteStore&&) = default;

  // Sorted by creation time, then id. Entries whose manifest is missing or corrupt are skipped;
  // when `problems` is given, one message per skipped entry is appended to it.
  std::vector<RouteManifest> list(std::vector<std::string>* problems = nullptr) const;
  bool exists(const std::string& id) const;
  // Throws bad_id, not_found, corrupt (manifest or keyframe file header unusable) or io.
  // A damaged keyframe file tail is not an error: see LoadedRoute::torn_tail.
  LoadedRoute load(const std::string& id) const;
  RouteManifest manifest(const std::string& id) const;
  // Starts a new route; throws already_exists if the id is taken. `config` must be an object.
  // Virtual so that a test can hold a caller inside this disk work (mkdir, writes, fsyncs).
  virtual std::unique_ptr<RouteWriter> create(const std::string& id, const std::string& name, CameraSize camera,
                                              const nlohmann::json& config);
  // Saves a whole route at once (e.g. built offline); the manifest name is route.name.
  RouteManifest save(const std::string& id, const Route& route, const nlohmann::json& config,
                     const nlohmann::json& metadata = nlohmann::json::object());
  RouteManifest rename(const std::string& id, const std::string& new_name);
  void remove(const std::string& id);
  // Call once at start-up, before this process creates, saves or removes any route: finishes
  // every route left unfinished (manifest complete == false) whose keyframes.bin no live
  // RouteWriter holds, with keyframe_count = the records that verify and metadata "recovered":
  // {"reason": "...", "at": <UTC>}; deletes hidden staging and trash folders and temp files
  // whose process (the pid in their name) has ended or is this one; reports damaged routes.
  RecoveryReport recover();
  // The JPEG thumbnail of keyframe k, if one was stored. k counts as LoadedRoute::route does, so
  // it maps k past any damaged range (keyframes.bin is read again only when it has changed).
  // Throws not_found for a missing route.
  std::optional<std::vector<std::uint8_t>> thumbnail(const std::string& id, std::int64_t k) const;
  // Experiences (multi-experience repeat). Every method throws bad_id / not_found for the route
  // as load() does, and bad_id for an experience id is_valid_route_id rejects.
  // Sorted by creation time, then id; an unreadable .json is skipped and reported in `problems`.
  std::vector<ExperienceInfo> experiences(const std::string& id, std::vector<std::string>* problems = nullptr) const;
  // Stores `experience` (its id is ignored: a fresh one is made) with `conditions` (an object).
  // Throws std::invalid_argument when it has not as many keyframes as the route, or a keyframe
  // encode_keyframe rejects; StoreError(io) when the disk refuses.
  ExperienceInfo keep_experience(const std::string& id, const Experience& experience,
                                 const nlohmann::json& conditions = nlohmann::json::object());
  // Every usable experience of the route; a corrupt one is reported and skipped, never thrown.
  LoadedExperiences load_experiences(const std::string& id) const;
  // Throws not_found when the route has no such experience.
  void remove_experience(const std::string& id, const std::string& experience_id);
  // After a repeat flown with `loaded` experiences: each one's repeats + 1 and its wins added
  // (wins[experience id], observations it matched best). Unknown or removed ids are skipped.
  void record_experience_use(const std::string& id, const std::vector<std::string>& loaded,
                             const std::vector<std::pair<std::string, std::int64_t>>& wins);
  // Deletes what `rule` says; returns the ids deleted, in the order deleted.
  std::vector<std::string> prune_experiences(const std::string& id, const ExperiencePruning& rule = {});

  // A fresh unique id derived from a display name ("Lab loop 2" -> "lab-loop-2", "-2"...).
  // Not a reservation: create() still throws already_exists if another caller took it first.
  std::string make_id(const std::string& name) const;

  const std::filesystem::path& data_dir() const { return data_dir_; }

 private:
  std::filesystem::path routes_dir() const;
  std::filesystem::path route_dir(const std::string& id) const;           // validates the id
  std::filesystem::path existing_route_dir(const std::string& id) const;  // + not_found

  std::filesystem::path data_dir_;
  std::shared_ptr<detail::RecordNumbers> record_numbers_;  // shared by copies of this store
};

}  // namespace semvtr
