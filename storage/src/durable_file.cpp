#include "semvtr/storage/durable_file.hpp"

#include "detail/file_io.hpp"
#include "semvtr/storage/store_error.hpp"

namespace semvtr {

void write_file_durably(const std::filesystem::path& path, const std::string& bytes, unsigned mode) {
  detail::write_file_atomic(path, bytes, static_cast<mode_t>(mode));
}

std::vector<std::filesystem::path> remove_abandoned_temporaries(const std::filesystem::path& dir) {
  std::error_code ec;
  std::vector<std::filesystem::path> removed;
  for (const auto& leftover : detail::abandoned_leftovers(dir, ec)) {
    std::error_code remove_ec;
    if (std::filesystem::remove_all(leftover, remove_ec) > 0) removed.push_back(leftover);
  }
  if (ec) throw StoreError(StoreError::Kind::io, dir.string() + ": cannot list: " + ec.message());
  return removed;
}

}  // namespace semvtr
