#include "semvtr/storage/data_dir_lock.hpp"

#include <unistd.h>

#include <system_error>

#include "detail/file_io.hpp"
#include "semvtr/storage/store_error.hpp"

namespace semvtr {
namespace {

namespace fs = std::filesystem;

// The holder's pid as DATA/lock says, or "unknown" when it has not written it yet.
std::string holder_pid(const fs::path& path) {
  std::string text;
  try {
    const std::vector<std::uint8_t> bytes = detail::read_file(path);
    text.assign(bytes.begin(), bytes.end());
  } catch (const StoreError&) {
    return "unknown";  // only the message loses the pid
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text.empty() ? "unknown" : text;
}

}  // namespace

DataDirLock::DataDirLock(const fs::path& data_dir) : path_(data_dir / "lock") {
  std::error_code ec;
  fs::create_directories(data_dir, ec);
  if (ec)
    throw StoreError(StoreError::Kind::io, data_dir.string() + ": cannot create the data directory: " + ec.message());
  std::optional<detail::FileLock> lock = detail::FileLock::try_exclusive(path_, true);
  if (!lock)
    throw StoreError(StoreError::Kind::in_use, data_dir.string() + " is in use by another semvtr process (pid " +
                                                   holder_pid(path_) + "); stop it or use --data OTHER");
  lock->write_contents(std::to_string(::getpid()) + "\n", path_);
  lock_ = std::make_unique<detail::FileLock>(std::move(*lock));
}

DataDirLock::~DataDirLock() = default;

}  // namespace semvtr
