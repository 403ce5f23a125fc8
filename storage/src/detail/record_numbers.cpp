#include "detail/record_numbers.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>

#include "detail/file_io.hpp"
#include "detail/keyframe_file.hpp"
#include "detail/route_layout.hpp"
#include "semvtr/storage/store_error.hpp"

namespace semvtr::detail {

std::shared_ptr<const std::vector<std::int64_t>> RecordNumbers::of(const std::filesystem::path& dir) {
  const std::filesystem::path file = keyframes_path(dir);
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) {
    if (errno == ENOENT)
      throw StoreError(StoreError::Kind::corrupt, file.string() + ": missing (the route folder is damaged)");
    throw_io(file, "stat");
  }
  const std::int64_t mtime_ns = std::int64_t{st.st_mtim.tv_sec} * 1'000'000'000 + st.st_mtim.tv_nsec;
  const auto same = [&](const Entry& e) {
    return e.dir == dir.string() && e.inode == st.st_ino && e.size == st.st_size && e.mtime_ns == mtime_ns;
  };
  {
    std::lock_guard lock(mutex_);
    const auto it = std::find_if(entries_.begin(), entries_.end(), same);
    if (it != entries_.end()) return it->numbers;
  }
  // Scanned outside the lock; a change between stat and read only makes the next call rescan.
  auto numbers = std::make_shared<const std::vector<std::int64_t>>(
      scan_keyframe_file(read_file(file), file.string()).record_numbers);
  std::lock_guard lock(mutex_);
  std::erase_if(entries_, [&](const Entry& e) { return e.dir == dir.string(); });
  entries_.push_front({dir.string(), st.st_ino, st.st_size, mtime_ns, numbers});
  if (entries_.size() > kRoutesKept) entries_.pop_back();
  return numbers;
}

}  // namespace semvtr::detail
