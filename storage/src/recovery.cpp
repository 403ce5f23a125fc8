// RouteStore::recover: finishing the routes a crash left unfinished, sweeping leftovers.

#include <optional>
#include <system_error>

#include "detail/file_io.hpp"
#include "detail/route_layout.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr {
namespace {

namespace fs = std::filesystem;

// Deletes the hidden leftovers directly in `dir` (staging and trash folders, temp files).
void sweep_in(const fs::path& dir, RecoveryReport& report) {
  std::error_code ec;
  const std::vector<fs::path> leftovers = detail::abandoned_leftovers(dir, ec);
  if (ec) report.damaged.push_back(dir.string() + ": cannot list: " + ec.message());
  for (const fs::path& leftover : leftovers) {
    fs::remove_all(leftover, ec);
    if (ec)
      report.damaged.push_back(leftover.string() + ": cannot delete this leftover: " + ec.message());
    else
      report.swept.push_back(leftover);
  }
}

void sweep_leftovers(const fs::path& routes_dir, RecoveryReport& report) {
  sweep_in(routes_dir, report);
  std::error_code ec;
  for (fs::directory_iterator it(routes_dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code type_ec;
    if (it->path().filename().string().front() == '.' || !it->is_directory(type_ec)) continue;
    sweep_in(it->path(), report);
    if (fs::is_directory(detail::thumbs_dir(it->path()), type_ec)) sweep_in(detail::thumbs_dir(it->path()), report);
    if (fs::is_directory(it->path() / "experiences", type_ec)) sweep_in(it->path() / "experiences", report);
  }
}

std::string recovery_reason(const LoadedRoute& loaded) {
  std::string reason = "the teach was interrupted (the process ended before the route was finished); " +
                       std::to_string(loaded.route.keyframes.size()) + " keyframes recovered from keyframes.bin";
  if (loaded.torn_tail) reason += "; the record being written was incomplete and is left out";
  if (!loaded.damaged.empty()) reason += "; " + std::to_string(loaded.damaged.size()) + " damaged stretches skipped";
  return reason;
}

void report_damage(const LoadedRoute& loaded, bool with_torn_tail, RecoveryReport& report) {
  for (const DamagedRange& d : loaded.damaged) report.damaged.push_back(d.message);
  if (with_torn_tail && loaded.torn_tail) report.damaged.push_back(*loaded.torn_tail);
}

// Finishes route `id` if it is unfinished and no live RouteWriter holds it; reports damage.
void recover_route(const RouteStore& store, const fs::path& dir, const RouteManifest& listed, RecoveryReport& report) {
  if (listed.complete) return report_damage(store.load(listed.id), true, report);
  const std::optional<detail::FileLock> writing = detail::FileLock::try_exclusive(detail::keyframes_path(dir));
  if (!writing) return;  // being taught right now by a running process
  const detail::FileLock manifest_lock = detail::FileLock::exclusive(dir);
  const LoadedRoute loaded = store.load(listed.id);  // read under the lock: a rename is kept
  if (loaded.manifest.complete) return report_damage(loaded, true, report);
  RouteManifest m = loaded.manifest;  // keyframe_count is already the records that verify
  m.complete = true;
  m.metadata["recovered"] = {{"reason", recovery_reason(loaded)}, {"at", detail::now_utc_iso()}};
  detail::write_manifest(dir, m);
  report.completed.push_back(m);
  report_damage(loaded, false, report);  // the torn tail is the interrupted write, said above
}

std::string recovered_reason(const RouteManifest& m) {
  const auto it = m.metadata.find("recovered");
  return it != m.metadata.end() && it->is_object() ? it->value("reason", std::string()) : std::string();
}

}  // namespace

RecoveryReport RouteStore::recover() {
  RecoveryReport report;
  sweep_leftovers(routes_dir(), report);
  std::vector<std::string> problems;
  for (const RouteManifest& listed : list(&problems)) {
    try {
      recover_route(*this, route_dir(listed.id), listed, report);
    } catch (const StoreError& e) {
      report.damaged.push_back(e.what());  // this route stays as it is; the others still recover
    }
  }
  report.damaged.insert(report.damaged.end(), problems.begin(), problems.end());
  return report;
}

std::vector<std::string> RecoveryReport::lines() const {
  std::vector<std::string> out;
  for (const RouteManifest& m : completed) out.push_back("recovered route " + m.id + ": " + recovered_reason(m));
  for (const fs::path& p : swept) out.push_back("swept " + p.string() + " (left by an interrupted write or removal)");
  for (const std::string& d : damaged) out.push_back("damaged: " + d);
  return out;
}

}  // namespace semvtr
