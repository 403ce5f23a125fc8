#include "semvtr/storage/route_store.hpp"

#include <algorithm>
#include <stdexcept>
#include <system_error>

#include "detail/file_io.hpp"
#include "detail/file_route_writer.hpp"
#include "detail/keyframe_file.hpp"
#include "detail/record_numbers.hpp"
#include "detail/route_layout.hpp"

namespace semvtr {
namespace {

namespace fs = std::filesystem;
using Kind = StoreError::Kind;

[[noreturn]] void throw_fs(const fs::path& path, const std::string& action, const std::error_code& ec) {
  throw StoreError(Kind::io, path.string() + ": cannot " + action + ": " + ec.message());
}

// A hidden folder being built; removed on destruction unless published.
class StagingDir {
 public:
  explicit StagingDir(const fs::path& routes_dir) : path_(routes_dir / detail::hidden_unique_name("staging")) {
    std::error_code ec;
    if (!fs::create_directory(path_, ec)) throw_fs(path_, "create directory", ec);
  }
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;
  ~StagingDir() {
    std::error_code ignored;  // cleanup of our own hidden folder; list() never shows it anyway
    if (!published_) fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

  // Moves the folder to `target` atomically; throws already_exists when the id was taken.
  void publish(const fs::path& target, const std::string& id) {
    detail::fsync_dir(path_);
    if (!detail::rename_no_replace(path_, target))
      throw StoreError(Kind::already_exists, "a route with id \"" + id + "\" already exists");
    published_ = true;
    detail::fsync_dir(target.parent_path());
  }

 private:
  fs::path path_;
  bool published_ = false;
};

RouteManifest new_manifest(const std::string& id, const std::string& name, CameraSize camera,
                           const nlohmann::json& config) {
  if (!config.is_object()) throw std::invalid_argument("route config must be a JSON object");
  RouteManifest m;
  m.id = id;
  m.name = name;
  m.created_utc = detail::now_utc_iso();
  m.camera = camera;
  m.config = config;
  return m;
}

// A route folder's manifest; a missing one means the folder is damaged, not that it is absent.
RouteManifest manifest_of(const fs::path& dir, const std::string& id) {
  RouteManifest m;
  try {
    m = detail::read_manifest(dir);
  } catch (const StoreError& e) {
    if (e.kind != Kind::not_found) throw;
    throw StoreError(Kind::corrupt, detail::manifest_path(dir).string() + ": missing (the route folder is damaged)");
  }
  m.id = id;  // the folder name is the id, even if the folder was copied under another name
  return m;
}

std::vector<std::uint8_t> read_keyframes(const fs::path& dir) {
  try {
    return detail::read_file(detail::keyframes_path(dir));
  } catch (const StoreError& e) {
    if (e.kind != Kind::not_found) throw;
    throw StoreError(Kind::corrupt, detail::keyframes_path(dir).string() + ": missing (the route folder is damaged)");
  }
}

// The number as written (its thumbnail's name) of the k-th record that verifies. Beyond the
// last one (a thumbnail is written before its record) the numbers run on from it.
std::int64_t record_number(const std::vector<std::int64_t>& numbers, std::int64_t k) {
  const auto size = static_cast<std::int64_t>(numbers.size());
  if (k < size) return numbers[static_cast<std::size_t>(k)];
  return size == 0 ? k : numbers.back() + (k - size + 1);
}

void add_warnings(LoadedRoute& loaded, const fs::path& dir) {
  const std::int64_t records = static_cast<std::int64_t>(loaded.route.keyframes.size());
  if (!loaded.manifest.complete)
    loaded.warnings.push_back(dir.string() + ": the route was never finished (teaching was interrupted); " +
                              std::to_string(records) + " keyframes recovered");
  else if (loaded.manifest.keyframe_count != records)
    loaded.warnings.push_back(detail::manifest_path(dir).string() + " says " +
                              std::to_string(loaded.manifest.keyframe_count) + " keyframes but keyframes.bin holds " +
                              std::to_string(records) + "; using the records");
  loaded.manifest.keyframe_count = records;
}

}  // namespace

RouteStore::RouteStore(std::filesystem::path data_dir)
    : data_dir_(std::move(data_dir)), record_numbers_(std::make_shared<detail::RecordNumbers>()) {
  std::error_code ec;
  fs::create_directories(routes_dir(), ec);
  if (ec || !fs::is_directory(routes_dir(), ec)) throw_fs(routes_dir(), "use as the routes directory", ec);
}

fs::path RouteStore::routes_dir() const { return data_dir_ / "routes"; }

fs::path RouteStore::route_dir(const std::string& id) const {
  detail::check_route_id(id);
  return routes_dir() / id;
}

fs::path RouteStore::existing_route_dir(const std::string& id) const {
  fs::path dir = route_dir(id);
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw StoreError(Kind::not_found, "no route with id \"" + id + "\" in " + routes_dir().string());
  return dir;
}

std::vector<RouteManifest> RouteStore::list(std::vector<std::string>* problems) const {
  std::vector<RouteManifest> out;
  std::error_code ec;
  for (fs::directory_iterator it(routes_dir(), ec), end; !ec && it != end; it.increment(ec)) {
    const std::string id = it->path().filename().string();
    if (id.front() == '.') continue;  // our staging and trash folders
    try {
      if (!is_valid_route_id(id)) throw StoreError(Kind::bad_id, it->path().string() + ": not a valid route id");
      std::error_code type_ec;
      if (!it->is_directory(type_ec)) throw StoreError(Kind::corrupt, it->path().string() + ": not a route folder");
      out.push_back(manifest_of(it->path(), id));
    } catch (const StoreError& e) {
      if (problems) problems->push_back(e.what());
    }
  }
  if (ec) throw_fs(routes_dir(), "list", ec);
  std::sort(out.begin(), out.end(), [](const RouteManifest& a, const RouteManifest& b) {
    return std::tie(a.created_utc, a.id) < std::tie(b.created_utc, b.id);
  });
  return out;
}

bool RouteStore::exists(const std::string& id) const {
  std::error_code ec;
  return fs::is_directory(route_dir(id), ec);
}

LoadedRoute RouteStore::load(const std::string& id) const {
  const fs::path dir = existing_route_dir(id);
  LoadedRoute loaded;
  loaded.manifest = manifest_of(dir, id);
  detail::KeyframeScan scan = detail::scan_keyframe_file(read_keyframes(dir), detail::keyframes_path(dir).string());
  loaded.route.name = loaded.manifest.name;
  loaded.route.camera = loaded.manifest.camera;
  loaded.route.keyframes = std::move(scan.keyframes);
  loaded.torn_tail = std::move(scan.torn_tail);
  loaded.torn_offset = scan.torn_offset;
  loaded.damaged = std::move(scan.damaged);
  add_warnings(loaded, dir);
  return loaded;
}

RouteManifest RouteStore::manifest(const std::string& id) const { return manifest_of(existing_route_dir(id), id); }

std::unique_ptr<RouteWriter> RouteStore::create(const std::string& id, const std::string& name, CameraSize camera,
                                                const nlohmann::json& config) {
  const fs::path target = route_dir(id);
  if (exists(id)) throw StoreError(Kind::already_exists, "a route with id \"" + id + "\" already exists");
  const RouteManifest m = new_manifest(id, name, camera, config);
  StagingDir staging(routes_dir());
  detail::write_manifest(staging.path(), m);
  detail::File keyframes = detail::File::create_new(detail::keyframes_path(staging.path()));
  // Locked before it is published, so recover() never mistakes it for a crashed teach.
  detail::FileLock writing = detail::FileLock::exclusive(detail::keyframes_path(staging.path()));
  keyframes.append_all(keyframe_file_header(), 0);
  keyframes.sync();
  staging.publish(target, id);  // the open file moves with its folder
  return std::make_unique<detail::FileRouteWriter>(target, m, std::move(keyframes), std::move(writing));
}

RouteManifest RouteStore::save(const std::string& id, const Route& route, const nlohmann::json& config,
                               const nlohmann::json& metadata) {
  const fs::path target = route_dir(id);
  if (!metadata.is_object()) throw std::invalid_argument("route metadata must be a JSON object");
  if (exists(id)) throw StoreError(Kind::already_exists, "a route with id \"" + id + "\" already exists");
  RouteManifest m = new_manifest(id, route.name, route.camera, config);
  m.keyframe_count = static_cast<std::int64_t>(route.keyframes.size());
  m.complete = true;
  m.metadata = metadata;
  std::vector<std::uint8_t> bytes = keyframe_file_header();
  for (const Keyframe& k : route.keyframes) {
    const std::vector<std::uint8_t> record = encode_record(k);
    bytes.insert(bytes.end(), record.begin(), record.end());
  }
  StagingDir staging(routes_dir());
  detail::File keyframes = detail::File::create_new(detail::keyframes_path(staging.path()));
  keyframes.append_all(bytes, 0);
  keyframes.sync();
  detail::write_manifest(staging.path(), m);
  staging.publish(target, id);
  return m;
}

RouteManifest RouteStore::rename(const std::string& id, const std::string& new_name) {
  const fs::path dir = existing_route_dir(id);
  const detail::FileLock lock = detail::FileLock::exclusive(dir);  // else a finish meanwhile is undone
  RouteManifest m = manifest_of(dir, id);
  m.name = new_name;
  detail::write_manifest(dir, m);
  return m;
}

void RouteStore::remove(const std::string& id) {
  const fs::path dir = existing_route_dir(id);
  const fs::path trash = routes_dir() / detail::hidden_unique_name("trash-" + id);
  std::error_code ec;
  fs::rename(dir, trash, ec);  // the route disappears at once, never half-deleted
  if (ec) throw_fs(dir, "remove", ec);
  detail::fsync_dir(routes_dir());
  fs::remove_all(trash, ec);
  if (ec) throw_fs(trash, "delete the removed route's files", ec);
}

std::optional<std::vector<std::uint8_t>> RouteStore::thumbnail(const std::string& id, std::int64_t k) const {
  const fs::path dir = existing_route_dir(id);
  if (k < 0) return std::nullopt;
  try {
    return detail::read_file(detail::thumb_path(dir, record_number(*record_numbers_->of(dir), k)));
  } catch (const StoreError& e) {
    if (e.kind != Kind::not_found) throw;
    return std::nullopt;
  }
}

std::string RouteStore::make_id(const std::string& name) const {
  const std::string base = detail::slug(name, kMaxRouteIdLength);
  if (!exists(base)) return base;
  for (int n = 2; n < 1'000'000; ++n) {
    const std::string suffix = "-" + std::to_string(n);
    std::string stem = base.substr(0, kMaxRouteIdLength - suffix.size());
    while (!stem.empty() && stem.back() == '-') stem.pop_back();
    const std::string candidate = stem + suffix;
    if (!exists(candidate)) return candidate;
  }
  throw StoreError(Kind::io, routes_dir().string() + ": no free route id for \"" + base + "\"");
}

}  // namespace semvtr
