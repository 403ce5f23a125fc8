// RouteStore's experiences: later repeats kept beside a route's keyframe file, in its format.

#include <algorithm>
#include <map>
#include <stdexcept>
#include <system_error>

#include "detail/file_io.hpp"
#include "detail/keyframe_file.hpp"
#include "detail/route_layout.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr {
namespace {

namespace fs = std::filesystem;
using Kind = StoreError::Kind;
using nlohmann::json;

constexpr const char* kExperienceFormat = "semvtr-experience";
constexpr int kExperienceFormatVersion = 1;

fs::path experiences_dir(const fs::path& route_dir) { return route_dir / "experiences"; }
fs::path info_path(const fs::path& route_dir, const std::string& e) {
  return experiences_dir(route_dir) / (e + ".json");
}
fs::path records_path(const fs::path& route_dir, const std::string& e) {
  return experiences_dir(route_dir) / (e + ".bin");
}

void check_experience_id(const std::string& e) {
  if (!is_valid_route_id(e)) throw StoreError(Kind::bad_id, "invalid experience id \"" + e.substr(0, 80) + "\"");
}

json to_json(const ExperienceInfo& info) {
  return {{"format", kExperienceFormat},
          {"format_version", kExperienceFormatVersion},
          {"id", info.id},
          {"created_utc", info.created_utc},
          {"conditions", info.conditions},
          {"keyframe_count", info.keyframe_count},
          {"matched_keyframes", info.matched_keyframes},
          {"repeats", info.repeats},
          {"wins", info.wins}};
}

// Throws StoreError(corrupt) naming the file: not JSON, not ours, a newer version, a bad key.
ExperienceInfo info_from_file(const fs::path& path, const std::string& e) {
  const std::vector<std::uint8_t> bytes = detail::read_file(path);
  try {
    const json j = json::parse(bytes.begin(), bytes.end());
    if (!j.is_object() || j.value("format", "") != kExperienceFormat)
      throw StoreError(Kind::corrupt,
                       path.string() + ": not a semvtr experience (\"format\" is not \"" + kExperienceFormat + "\")");
    if (j.at("format_version").get<int>() != kExperienceFormatVersion)
      throw StoreError(Kind::corrupt, path.string() + ": experience format_version " + j.at("format_version").dump() +
                                          " is not supported (this build reads 1)");
    ExperienceInfo info;
    info.id = e;  // the file name is the id
    info.created_utc = j.at("created_utc").get<std::string>();
    info.conditions = j.value("conditions", json::object());
    info.keyframe_count = j.at("keyframe_count").get<std::int64_t>();
    info.matched_keyframes = j.value("matched_keyframes", std::int64_t{0});
    info.repeats = j.value("repeats", std::int64_t{0});
    info.wins = j.value("wins", std::int64_t{0});
    return info;
  } catch (const json::exception& x) {
    throw StoreError(Kind::corrupt, path.string() + ": unreadable experience info: " + x.what());
  }
}

void write_info(const fs::path& route_dir, const ExperienceInfo& info) {
  detail::write_file_atomic(info_path(route_dir, info.id), to_json(info).dump(2) + "\n");
}

std::vector<ExperienceInfo> list_in(const fs::path& route_dir, std::vector<std::string>* problems) {
  std::vector<ExperienceInfo> out;
  const fs::path dir = experiences_dir(route_dir);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    const std::string e = p.stem().string();
    if (p.extension() != ".json" || e.empty() || e.front() == '.') continue;  // records, temp files
    try {
      if (!is_valid_route_id(e)) throw StoreError(Kind::corrupt, p.string() + ": not a valid experience id");
      out.push_back(info_from_file(p, e));
    } catch (const StoreError& x) {
      if (problems) problems->push_back(x.what());
    }
  }
  if (ec) throw StoreError(Kind::io, dir.string() + ": cannot list: " + ec.message());
  std::sort(out.begin(), out.end(), [](const ExperienceInfo& a, const ExperienceInfo& b) {
    return std::tie(a.created_utc, a.id) < std::tie(b.created_utc, b.id);
  });
  return out;
}

// "exp-20261222-150312-123" from "2026-12-22T15:03:12.123Z".
std::string id_from_time(const std::string& utc) {
  std::string digits;
  for (char c : utc)
    if (c >= '0' && c <= '9') digits += c;
  return "exp-" + digits.substr(0, 8) + "-" + digits.substr(8, 6) + "-" + digits.substr(14, 3);
}

// The experience's keyframes, or a message saying why the file cannot be used.
std::vector<Keyframe> read_records(const fs::path& path, std::int64_t expected, std::string& problem) {
  try {
    detail::KeyframeScan scan = detail::scan_keyframe_file(detail::read_file(path), path.string());
    if (scan.torn_tail)
      problem = *scan.torn_tail;
    else if (!scan.damaged.empty())
      problem = scan.damaged.front().message;
    // Alignment is by position: a lost record would shift every later one onto the wrong keyframe.
    else if (static_cast<std::int64_t>(scan.keyframes.size()) != expected)
      problem = path.string() + ": holds " + std::to_string(scan.keyframes.size()) + " records, the route " +
                std::to_string(expected) + " keyframes";
    else
      return std::move(scan.keyframes);
  } catch (const StoreError& x) {
    problem = x.what();
  }
  problem += " (experience skipped)";
  return {};
}

}  // namespace

std::vector<ExperienceInfo> RouteStore::experiences(const std::string& id, std::vector<std::string>* problems) const {
  return list_in(existing_route_dir(id), problems);
}

ExperienceInfo RouteStore::keep_experience(const std::string& id, const Experience& experience,
                                           const nlohmann::json& conditions) {
  const fs::path dir = existing_route_dir(id);
  if (!conditions.is_object()) throw std::invalid_argument("experience conditions must be a JSON object");
  const RouteManifest m = manifest(id);
  if (static_cast<std::int64_t>(experience.keyframes.size()) != m.keyframe_count)
    throw std::invalid_argument("an experience of route " + id + " needs " + std::to_string(m.keyframe_count) +
                                " keyframes, one per taught keyframe; it has " +
                                std::to_string(experience.keyframes.size()));
  ExperienceInfo info;
  info.created_utc = detail::now_utc_iso();
  info.conditions = conditions;
  info.keyframe_count = m.keyframe_count;
  std::vector<std::uint8_t> bytes = keyframe_file_header();
  for (const Keyframe& k : experience.keyframes) {
    const std::vector<std::uint8_t> record = encode_record(k);
    bytes.insert(bytes.end(), record.begin(), record.end());
    if (!k.scene.objects.empty()) ++info.matched_keyframes;
  }
  std::error_code ec;
  fs::create_directories(experiences_dir(dir), ec);
  if (ec) throw StoreError(Kind::io, experiences_dir(dir).string() + ": cannot create: " + ec.message());
  const detail::FileLock lock = detail::FileLock::exclusive(dir);  // the id is chosen and taken under it
  const std::string base = id_from_time(info.created_utc);
  info.id = base;
  for (int n = 2; fs::exists(info_path(dir, info.id), ec); ++n) info.id = base + "-" + std::to_string(n);
  detail::write_file_atomic(records_path(dir, info.id), bytes);
  try {
    write_info(dir, info);  // last: the experience appears whole or not at all
  } catch (const StoreError&) {
    fs::remove(records_path(dir, info.id), ec);  // no records left without their info
    throw;
  }
  return info;
}

LoadedExperiences RouteStore::load_experiences(const std::string& id) const {
  LoadedExperiences out;
  const fs::path dir = existing_route_dir(id);
  const LoadedRoute route = load(id);
  const std::vector<ExperienceInfo> listed = list_in(dir, &out.problems);
  if (listed.empty()) return out;
  if (route.torn_tail || !route.damaged.empty()) {
    for (const ExperienceInfo& info : listed)
      out.problems.push_back(records_path(dir, info.id).string() +
                             ": the route's keyframe file is damaged, so its "
                             "keyframes no longer line up with the experience (experience skipped)");
    return out;
  }
  const auto keyframes = static_cast<std::int64_t>(route.route.keyframes.size());
  for (const ExperienceInfo& info : listed) {
    std::string problem;
    if (info.keyframe_count != keyframes) {
      out.problems.push_back(info_path(dir, info.id).string() + ": made for " + std::to_string(info.keyframe_count) +
                             " keyframes, the route has " + std::to_string(keyframes) + " (experience skipped)");
      continue;
    }
    std::vector<Keyframe> kf = read_records(records_path(dir, info.id), keyframes, problem);
    if (!problem.empty()) {
      out.problems.push_back(problem);
      continue;
    }
    out.experiences.push_back({info.id, std::move(kf)});
    out.info.push_back(info);
  }
  return out;
}

void RouteStore::remove_experience(const std::string& id, const std::string& experience_id) {
  const fs::path dir = existing_route_dir(id);
  check_experience_id(experience_id);
  const detail::FileLock lock = detail::FileLock::exclusive(dir);
  std::error_code ec;
  // The .json first: without it the experience is gone, whatever happens to the .bin.
  if (!fs::remove(info_path(dir, experience_id), ec)) {
    if (ec) throw StoreError(Kind::io, info_path(dir, experience_id).string() + ": cannot delete: " + ec.message());
    throw StoreError(Kind::not_found, "route \"" + id + "\" has no experience \"" + experience_id + "\"");
  }
  detail::fsync_dir(experiences_dir(dir));
  fs::remove(records_path(dir, experience_id), ec);
  if (ec) throw StoreError(Kind::io, records_path(dir, experience_id).string() + ": cannot delete: " + ec.message());
}

void RouteStore::record_experience_use(const std::string& id, const std::vector<std::string>& loaded,
                                       const std::vector<std::pair<std::string, std::int64_t>>& wins) {
  const fs::path dir = existing_route_dir(id);
  const detail::FileLock lock = detail::FileLock::exclusive(dir);  // read-modify-write of each .json
  std::map<std::string, std::int64_t> won(wins.begin(), wins.end());
  for (const std::string& e : loaded) {
    if (!is_valid_route_id(e)) continue;
    std::error_code ec;
    if (!fs::exists(info_path(dir, e), ec)) continue;  // pruned or removed meanwhile
    ExperienceInfo info;
    try {
      info = info_from_file(info_path(dir, e), e);
    } catch (const StoreError& x) {
      if (x.kind != Kind::corrupt) throw;
      continue;  // load_experiences reports it; counting its use cannot mend it
    }
    info.repeats += 1;
    info.wins += won[e];
    write_info(dir, info);
  }
}

std::vector<std::string> RouteStore::prune_experiences(const std::string& id, const ExperiencePruning& rule) {
  std::vector<ExperienceInfo> kept = experiences(id);
  std::vector<std::string> gone;
  if (rule.max_idle_repeats > 0) {
    std::erase_if(kept, [&](const ExperienceInfo& info) {
      if (info.wins > 0 || info.repeats < rule.max_idle_repeats) return false;
      gone.push_back(info.id);
      return true;
    });
  }
  if (rule.max_count > 0)
    for (std::size_t i = 0; static_cast<std::int64_t>(kept.size() - i) > rule.max_count; ++i)
      gone.push_back(kept[i].id);
  for (const std::string& e : gone) remove_experience(id, e);
  return gone;
}

}  // namespace semvtr
