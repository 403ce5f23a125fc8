#pragma once
// What was read from a flight file, remembered per file, so that listing the flights reads each
// finished flight once per process, not once per call. A file whose inode, size or modification
// time changed (a flight being recorded) is read again.

#include <sys/types.h>

#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

#include "semvtr/storage/flight_store.hpp"

namespace semvtr::detail {

struct FileStamp {
  ino_t inode = 0;
  off_t size = 0;
  std::int64_t mtime_ns = 0;
  bool operator==(const FileStamp&) const = default;
  // Throws StoreError(not_found) when the file is gone, else (io) when it cannot be stat'ed.
  static FileStamp of(const std::filesystem::path& file);
};

// At most `Kept` files remembered; the least recently read go.
template <typename T, std::size_t Kept> class FileMemo {
 public:
  // The remembered value of `file`, or `read()`'s (remembered). Throws what read() throws,
  // StoreError(not_found) when the file is gone.
  T of(const std::filesystem::path& file, const std::function<T()>& read) {
    const FileStamp stamp = FileStamp::of(file);
    {
      std::lock_guard lock(mutex_);
      for (const Entry& e : entries_)
        if (e.file == file.string() && e.stamp == stamp) return e.value;
    }
    T value = read();  // outside the lock: a change meanwhile only makes the next call read again
    std::lock_guard lock(mutex_);
    std::erase_if(entries_, [&](const Entry& e) { return e.file == file.string(); });
    entries_.push_front({file.string(), stamp, value});
    if (entries_.size() > Kept) entries_.pop_back();
    return value;
  }

 private:
  struct Entry {
    std::string file;
    FileStamp stamp;
    T value;
  };
  std::mutex mutex_;
  std::deque<Entry> entries_;  // newest first
};

// Summaries are a few kB each, mostly the configuration.
class FlightSummaries : public FileMemo<FlightSummary, 1024> {};
// Timelines are up to ~200 kB (2000 samples, an hour of 1 Hz image places).
class FlightTimelines : public FileMemo<FlightTimeline, 16> {};

}  // namespace semvtr::detail
