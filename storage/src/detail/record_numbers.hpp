#pragma once
// The numbers as written of a route's verifying keyframe records (thumbnail names), remembered per
// keyframes.bin so that fetching every thumbnail of a route reads the file once, not once each.

#include <sys/types.h>

#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace semvtr::detail {

class RecordNumbers {
 public:
  static constexpr std::size_t kRoutesKept = 16;  // least recently scanned routes are forgotten

  // Rescans keyframes.bin in `dir` only when its inode, size or modification time changed.
  // Throws StoreError as reading the file does.
  std::shared_ptr<const std::vector<std::int64_t>> of(const std::filesystem::path& dir);

 private:
  struct Entry {
    std::string dir;
    ino_t inode = 0;
    off_t size = 0;
    std::int64_t mtime_ns = 0;
    std::shared_ptr<const std::vector<std::int64_t>> numbers;
  };
  std::mutex mutex_;
  std::deque<Entry> entries_;  // newest first
};

}  // namespace semvtr::detail
