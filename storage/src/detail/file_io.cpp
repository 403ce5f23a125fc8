#include "detail/file_io.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <random>

#include "semvtr/storage/store_error.hpp"

namespace semvtr::detail {
namespace {

void write_fd_all(int fd, const std::uint8_t* data, std::size_t size, const fs::path& path) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw_io(path, "write");
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

void write_atomic_bytes(const fs::path& path, const std::uint8_t* data, std::size_t size, mode_t mode) {
  const fs::path temp = path.parent_path() / hidden_unique_name(path.filename().string());
  try {
    File file = File::create_new(temp, mode);
    file.append_all(std::vector<std::uint8_t>(data, data + size), 0);
    file.sync();
  } catch (const StoreError&) {
    ::unlink(temp.c_str());
    throw;
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int saved = errno;
    ::unlink(temp.c_str());
    errno = saved;
    throw_io(path, "rename a temporary file onto");
  }
  fsync_dir(path.parent_path());
}

int open_for_lock(const fs::path& path, bool create) {
  const int fd =
      create ? ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644) : ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 && errno == ENOENT) throw StoreError(StoreError::Kind::not_found, path.string() + ": is missing");
  if (fd < 0) throw_io(path, "open for locking");
  return fd;
}

int flock_retrying(int fd, int operation) {
  int rc = ::flock(fd, operation);
  while (rc != 0 && errno == EINTR) rc = ::flock(fd, operation);
  return rc;
}

}  // namespace

void throw_io(const fs::path& path, const std::string& action) {
  throw StoreError(StoreError::Kind::io, path.string() + ": cannot " + action + ": " + std::strerror(errno));
}

File File::create_new(const fs::path& path, mode_t mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) throw_io(path, "create");
  return File(fd, path);
}

File File::open_append(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) throw_io(path, "open for appending");
  return File(fd, path);
}

File::File(File&& other) noexcept : fd_(other.fd_), path_(std::move(other.path_)), damaged_(other.damaged_) {
  other.fd_ = -1;
}

File& File::operator=(File&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    path_ = std::move(other.path_);
    damaged_ = other.damaged_;
    other.fd_ = -1;
  }
  return *this;
}

File::~File() {
  if (fd_ >= 0) ::close(fd_);
}

void File::append_all(const std::vector<std::uint8_t>& bytes, std::uint64_t size_before) {
  if (damaged_)
    throw StoreError(StoreError::Kind::io, path_.string() +
                                               ": an earlier failed write left a partial record; "
                                               "finish this route and teach again");
  try {
    write_fd_all(fd_, bytes.data(), bytes.size(), path_);
  } catch (const StoreError&) {
    const int saved = errno;
    // A partial record would hide every later one from the loader: cut it off.
    damaged_ = ::ftruncate(fd_, static_cast<off_t>(size_before)) != 0;
    errno = saved;
    throw;
  }
}

void File::sync() {
  if (::fdatasync(fd_) != 0) throw_io(path_, "flush (fdatasync)");
}

FileLock FileLock::exclusive(const fs::path& path) {
  const int fd = open_for_lock(path, false);
  if (flock_retrying(fd, LOCK_EX) != 0) {
    const int saved = errno;
    ::close(fd);
    errno = saved;
    throw_io(path, "lock");
  }
  return FileLock(fd);
}

std::optional<FileLock> FileLock::try_exclusive(const fs::path& path, bool create) {
  const int fd = open_for_lock(path, create);
  if (flock_retrying(fd, LOCK_EX | LOCK_NB) == 0) return FileLock(fd);
  const int saved = errno;
  ::close(fd);
  errno = saved;
  if (saved == EWOULDBLOCK) return std::nullopt;
  throw_io(path, "lock");
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor of this open releases the lock
}

void FileLock::write_contents(const std::string& text, const fs::path& path) {
  if (::ftruncate(fd_, 0) != 0) throw_io(path, "truncate");
  const auto* data = reinterpret_cast<const std::uint8_t*>(text.data());
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::pwrite(fd_, data + done, text.size() - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw_io(path, "write");
    done += static_cast<std::size_t>(n);
  }
}

void write_file_atomic(const fs::path& path, const std::string& bytes, mode_t mode) {
  write_atomic_bytes(path, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), mode);
}

void write_file_atomic(const fs::path& path, const std::vector<std::uint8_t>& bytes, mode_t mode) {
  write_atomic_bytes(path, bytes.data(), bytes.size(), mode);
}

void fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw_io(dir, "open directory");
  const int rc = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  errno = saved;
  if (rc != 0) throw_io(dir, "fsync directory");
}

std::vector<std::uint8_t> read_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 && errno == ENOENT) throw StoreError(StoreError::Kind::not_found, path.string() + ": file is missing");
  if (fd < 0) throw_io(path, "open");
  std::vector<std::uint8_t> bytes;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && st.st_size > 0) bytes.reserve(static_cast<std::size_t>(st.st_size));
  std::uint8_t buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int saved = errno;
      ::close(fd);
      errno = saved;
      throw_io(path, "read");
    }
    if (n == 0) break;
    bytes.insert(bytes.end(), buffer, buffer + n);
  }
  ::close(fd);
  return bytes;
}

bool rename_no_replace(const fs::path& from, const fs::path& to) {
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return true;
  if (errno == EEXIST) return false;
  throw_io(to, "rename " + from.string() + " to");
}

std::string hidden_unique_name(const std::string& tag) {
  std::random_device random;
  const std::uint64_t r = (std::uint64_t{random()} << 32) ^ random();
  char suffix[40];
  std::snprintf(suffix, sizeof suffix, "-%ld-%016llx", static_cast<long>(::getpid()),
                static_cast<unsigned long long>(r));
  return "." + tag + suffix;
}

std::optional<long> hidden_name_pid(const std::string& name) {
  constexpr std::size_t kRandomDigits = 16;
  const std::size_t last = name.rfind('-');
  if (name.empty() || name[0] != '.' || last == std::string::npos || last < 2 ||
      name.size() - last - 1 != kRandomDigits ||
      !std::all_of(name.begin() + static_cast<std::ptrdiff_t>(last) + 1, name.end(),
                   [](unsigned char c) { return std::isxdigit(c) != 0; }))
    return std::nullopt;
  const std::size_t before = name.rfind('-', last - 1);
  if (before == std::string::npos || before < 2) return std::nullopt;  // ".<tag>-": a tag of 1+
  long pid = 0;
  const char* first = name.data() + before + 1;
  const char* end = name.data() + last;
  const auto [ptr, ec] = std::from_chars(first, end, pid);
  if (ec != std::errc() || ptr != end || first == end || pid <= 0) return std::nullopt;
  return pid;
}

bool owner_gone(long pid) {
  if (pid == static_cast<long>(::getpid())) return true;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

std::vector<fs::path> abandoned_leftovers(const fs::path& dir, std::error_code& ec) {
  std::vector<fs::path> out;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::optional<long> pid = hidden_name_pid(it->path().filename().string());
    if (pid && owner_gone(*pid)) out.push_back(it->path());
  }
  return out;
}

}  // namespace semvtr::detail
