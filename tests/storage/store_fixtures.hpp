#pragma once
// Shared helpers for the storage tests: a fresh temporary data directory and sample keyframes.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "semvtr/core/types.hpp"

namespace semvtr::test {

// A directory that exists for one test and is deleted after it.
class TempDir {
 public:
  TempDir() {
    std::random_device random;
    path_ = std::filesystem::temp_directory_path() /
            ("semvtr-storage-test-" + std::to_string(random()) + "-" + std::to_string(random()));
    std::filesystem::create_directories(path_);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// A keyframe whose values sit on the storage grid (half pixels, confidence k/255), so that it
// survives a round trip exactly; `n` objects, pose when `with_pose`.
inline Keyframe grid_keyframe(int seed, int n, bool with_pose = true) {
  Keyframe k;
  k.timestamp_s = 0.18 * seed;
  if (with_pose) k.T_world_body = Pose{1.5 * seed, -0.25 * seed, 1.2, 0.01 * seed};
  for (int i = 0; i < n; ++i) {
    Detection d;
    d.class_id = (seed * 7 + i * 13) % 80;
    d.box = Box{10.5f * i + seed, 20.0f + i, 100.5f + 3 * i + seed, 240.0f + 0.5f * i};
    d.confidence = static_cast<float>(140 + (seed + i) % 100) / 255.0f;
    k.scene.objects.push_back(d);
  }
  return k;
}

// Class names are derived from class ids when decoding; give the expected keyframe its names.
Keyframe with_coco_names(Keyframe k);

inline std::vector<std::uint8_t> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The pid of a process that has ended (a child that exited at once).
inline long ended_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  return child;
}

// A leftover's name as hidden_unique_name makes it: ".<tag>-<pid>-<16 hex digits>".
inline std::string hidden(const std::string& tag, long pid) {
  return "." + tag + "-" + std::to_string(pid) + "-0123456789abcdef";
}

inline void write_bytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

}  // namespace semvtr::test
