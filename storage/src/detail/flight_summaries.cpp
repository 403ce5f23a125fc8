#include "detail/flight_summaries.hpp"

#include <sys/stat.h>

#include <cerrno>

#include "detail/file_io.hpp"

namespace semvtr::detail {

FileStamp FileStamp::of(const std::filesystem::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) {
    if (errno == ENOENT) throw StoreError(StoreError::Kind::not_found, "no flight " + file.stem().string());
    throw_io(file, "stat");
  }
  return {st.st_ino, st.st_size, std::int64_t{st.st_mtim.tv_sec} * 1'000'000'000 + st.st_mtim.tv_nsec};
}

}  // namespace semvtr::detail
