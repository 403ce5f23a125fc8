#pragma once
// One process per data directory: an flock(2) on DATA/lock, held for the lock's lifetime, so a
// second server cannot delete or finish the routes of the first. The kernel releases it when the
// holder dies (kill -9 too), so a crash never leaves DATA locked. DATA/lock holds the holder's
// pid, for the error message; the file itself is left in place.

#include <filesystem>
#include <memory>

namespace semvtr {

namespace detail {
class FileLock;
}

class DataDirLock {
 public:
  // Creates DATA if missing. Throws StoreError(in_use) "DATA is in use by another semvtr process
  // (pid 1234); stop it or use --data OTHER" when another open holds the lock (even in this
  // process), StoreError(io) when DATA/lock cannot be created or locked.
  explicit DataDirLock(const std::filesystem::path& data_dir);
  ~DataDirLock();
  DataDirLock(const DataDirLock&) = delete;
  DataDirLock& operator=(const DataDirLock&) = delete;

  const std::filesystem::path& path() const { return path_; }  // DATA/lock

 private:
  std::filesystem::path path_;
  std::unique_ptr<detail::FileLock> lock_;
};

}  // namespace semvtr
