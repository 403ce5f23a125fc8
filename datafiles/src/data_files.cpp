#include "semvtr/datafiles/data_files.hpp"

#include <cstdlib>

#ifndef SEMVTR_BUILD_DIR
#define SEMVTR_BUILD_DIR ""
#endif
#ifndef SEMVTR_SOURCE_DIR
#define SEMVTR_SOURCE_DIR ""
#endif
#ifndef SEMVTR_INSTALL_DATA_DIR
#define SEMVTR_INSTALL_DATA_DIR ""
#endif

namespace semvtr {

namespace fs = std::filesystem;

namespace {

fs::path variable(const char* name) {
  const char* v = std::getenv(name);
  return v ? fs::path(v) : fs::path();
}

// Whether `path` lies inside `dir` (both made absolute and normalised first).
bool inside(const fs::path& path, const fs::path& dir) {
  if (path.empty() || dir.empty()) return false;
  std::error_code ec_path, ec_dir;
  const fs::path p = fs::weakly_canonical(path, ec_path), d = fs::weakly_canonical(dir, ec_dir);
  if (ec_path || ec_dir) return false;
  const fs::path rel = p.lexically_relative(d);
  return !rel.empty() && *rel.begin() != "..";
}

}  // namespace

DataEnvironment current_data_environment() {
  DataEnvironment env;
  env.data_dir_variable = variable("SEMVTR_DATA_DIR");
  std::error_code ec;
  env.executable = fs::read_symlink("/proc/self/exe", ec);
  env.build_dir = SEMVTR_BUILD_DIR;
  env.source_dir = SEMVTR_SOURCE_DIR;
  env.install_data_dir = SEMVTR_INSTALL_DATA_DIR;
  env.xdg_data_home = variable("XDG_DATA_HOME");
  env.home = variable("HOME");
  env.current_dir = fs::current_path(ec);
  return env;
}

std::vector<DataPlace> data_places(const DataEnvironment& env) {
  std::vector<DataPlace> places;
  const auto add = [&](const fs::path& dir, const char* why) {
    if (dir.empty()) return;
    fs::path normal = dir.lexically_normal();
    if (normal.has_parent_path() && normal.filename().empty()) normal = normal.parent_path();  // "a/b/" is "a/b"
    for (const DataPlace& p : places)
      if (p.dir == normal) return;
    places.push_back({normal, why});
  };
  add(env.data_dir_variable, "$SEMVTR_DATA_DIR");
  if (!env.executable.empty()) {
    const fs::path bin = env.executable.parent_path();
    add(bin, "next to the executable");
    add(bin.parent_path() / "share" / "semvtr", "the executable's ../share/semvtr");
  }
  if (inside(env.executable, env.build_dir)) add(env.source_dir, "the source tree of this build");
  add(env.install_data_dir, "the install prefix");
  if (!env.xdg_data_home.empty())
    add(env.xdg_data_home / "semvtr", "$XDG_DATA_HOME/semvtr");
  else if (!env.home.empty())
    add(env.home / ".local" / "share" / "semvtr", "the user data dir");
  add(env.current_dir, "the current directory");
  return places;
}

fs::path find_data_file(const fs::path& relative, const std::vector<DataPlace>& places, const std::string& what,
                        const std::string& remedy) {
  std::string tried;
  for (const DataPlace& p : places) {
    const fs::path candidate = p.dir / relative;
    std::error_code ec;
    if (fs::exists(candidate, ec)) return candidate;
    tried += "\n  " + candidate.string() + " (" + p.why + ")";
  }
  if (places.empty()) tried = "\n  (no place: the executable's path and the current directory are unknown)";
  throw DataFileNotFound(what + " '" + relative.string() + "' not found; looked in:" + tried +
                         (remedy.empty() ? "" : "\n" + remedy));
}

fs::path find_data_file(const fs::path& relative, const std::string& what, const std::string& remedy) {
  return find_data_file(relative, data_places(current_data_environment()), what, remedy);
}

}  // namespace semvtr
