#pragma once
// POSIX file helpers with the durability the store promises; every failure is StoreError(io)
// naming the path and the operating system's reason.

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

namespace semvtr::detail {

namespace fs = std::filesystem;

[[noreturn]] void throw_io(const fs::path& path, const std::string& action);  // uses errno

// An open file descriptor, closed on destruction.
class File {
 public:
  // For appending; fails if it exists. `mode` before the umask.
  static File create_new(const fs::path& path, mode_t mode = 0644);
  static File open_append(const fs::path& path);
  File(File&& other) noexcept;
  File& operator=(File&& other) noexcept;
  ~File();

  // Writes all bytes; on failure cuts the file back to `size_before` and throws. If even that
  // fails, every later call throws too.
  void append_all(const std::vector<std::uint8_t>& bytes, std::uint64_t size_before);
  void sync();  // fdatasync
  const fs::path& path() const { return path_; }

 private:
  File(int fd, fs::path path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  fs::path path_;
  bool damaged_ = false;  // a failed write could not be cut back: appending more would hide it
};

// An flock(2) on a file or folder, held until destroyed. The kernel drops it when the process
// dies, so a crash never leaves one behind; two opens conflict even within one process.
class FileLock {
 public:
  // Waits for the lock. Throws StoreError(not_found) when `path` does not exist, (io) otherwise.
  static FileLock exclusive(const fs::path& path);
  // Without waiting: nullopt when another open holds it. With `create`, makes a missing file.
  static std::optional<FileLock> try_exclusive(const fs::path& path, bool create = false);
  FileLock(FileLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  FileLock& operator=(FileLock&&) = delete;
  ~FileLock();
  // Replaces the locked file's contents (e.g. the holder's pid).
  void write_contents(const std::string& text, const fs::path& path);

 private:
  explicit FileLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

// Writes `bytes` to `path` atomically: temp file beside it, fsync, rename, fsync the directory.
// The temporary file is created with `mode` (before the umask), so the contents are never
// readable more widely than the final file.
void write_file_atomic(const fs::path& path, const std::string& bytes, mode_t mode = 0644);
void write_file_atomic(const fs::path& path, const std::vector<std::uint8_t>& bytes, mode_t mode = 0644);
void fsync_dir(const fs::path& dir);
// The whole file; throws StoreError(not_found) when it does not exist, (io) when unreadable.
std::vector<std::uint8_t> read_file(const fs::path& path);
// rename(2) that fails with EEXIST instead of replacing an existing target (renameat2 NOREPLACE).
// Returns false when the target exists.
bool rename_no_replace(const fs::path& from, const fs::path& to);
// A name no other caller in this or another process picks: ".<tag>-<pid>-<random>".
std::string hidden_unique_name(const std::string& tag);
// The pid in a name hidden_unique_name made, or nullopt for any other name.
std::optional<long> hidden_name_pid(const std::string& name);
// Whether a leftover named with `pid` may go: its process has ended, or it is this process,
// which (sweeps run before it writes) can only have inherited the pid of a dead one.
bool owner_gone(long pid);
// The entries directly in `dir` named by hidden_unique_name whose owner_gone; `ec` reports a
// listing failure (what was listed until then is returned).
std::vector<fs::path> abandoned_leftovers(const fs::path& dir, std::error_code& ec);

}  // namespace semvtr::detail
