#pragma once
// Flight summaries remembered per file, so that listing the flights reads each finished flight
// once per process, not once per call. A file whose inode, size or modification time changed
// (a flight being recorded) is read again.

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

class FlightSummaries {
 public:
  // Flights remembered (a few kB each, mostly the configuration); the least recently read go.
  static constexpr std::size_t kKept = 1024;

  // The remembered summary of `file`, or `read()`'s (remembered). Throws what read() throws,
  // StoreError(not_found) when the file is gone.
  FlightSummary of(const std::filesystem::path& file, const std::function<FlightSummary()>& read);

 private:
  struct Stamp {
    ino_t inode = 0;
    off_t size = 0;
    std::int64_t mtime_ns = 0;
    bool operator==(const Stamp&) const = default;
  };
  struct Entry {
    std::string file;
    Stamp stamp;
    FlightSummary summary;
  };
  static Stamp stamp_of(const std::filesystem::path& file);

  std::mutex mutex_;
  std::deque<Entry> entries_;  // newest first
};

}  // namespace semvtr::detail
