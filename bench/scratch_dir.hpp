#pragma once
// A data directory for one benchmark run, deleted afterwards.

#include <filesystem>
#include <random>
#include <string>

namespace semvtr::bench {

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag)
      : path_(std::filesystem::temp_directory_path() /
              ("semvtr-" + tag + "-" + std::to_string(std::random_device{}()))) {}
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace semvtr::bench
