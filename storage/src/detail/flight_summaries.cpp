#include "detail/flight_summaries.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>

#include "detail/file_io.hpp"

namespace semvtr::detail {

FlightSummaries::Stamp FlightSummaries::stamp_of(const std::filesystem::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) {
    if (errno == ENOENT) throw StoreError(StoreError::Kind::not_found, "no flight " + file.stem().string());
    throw_io(file, "stat");
  }
  return {st.st_ino, st.st_size, std::int64_t{st.st_mtim.tv_sec} * 1'000'000'000 + st.st_mtim.tv_nsec};
}

FlightSummary FlightSummaries::of(const std::filesystem::path& file, const std::function<FlightSummary()>& read) {
  const Stamp stamp = stamp_of(file);
  {
    std::lock_guard lock(mutex_);
    const auto it = std::find_if(entries_.begin(), entries_.end(),
                                 [&](const Entry& e) { return e.file == file.string() && e.stamp == stamp; });
    if (it != entries_.end()) return it->summary;
  }
  FlightSummary summary = read();  // outside the lock: a change meanwhile only makes the next call read again
  std::lock_guard lock(mutex_);
  std::erase_if(entries_, [&](const Entry& e) { return e.file == file.string(); });
  entries_.push_front({file.string(), stamp, summary});
  if (entries_.size() > kKept) entries_.pop_back();
  return summary;
}

}  // namespace semvtr::detail
