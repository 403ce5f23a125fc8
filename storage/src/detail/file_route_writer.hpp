#pragma once
// The RouteWriter behind RouteStore::create: appends to keyframes.bin in an existing route folder.

#include <filesystem>

#include "detail/file_io.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr::detail {

class FileRouteWriter final : public RouteWriter {
 public:
  // `keyframes` is open for appending and already holds the file header; `writing` locks it
  // for the writer's lifetime: a route whose keyframes.bin nobody locks is not being taught.
  FileRouteWriter(fs::path route_dir, RouteManifest manifest, File keyframes, FileLock writing);

  void append(const Keyframe& keyframe, const std::vector<std::uint8_t>& jpeg_thumbnail) override;
  std::int64_t count() const override { return count_; }
  RouteManifest finish(const nlohmann::json& metadata) override;

 private:
  void write_thumbnail(const std::vector<std::uint8_t>& jpeg);
  std::string current_name() const;

  fs::path route_dir_;
  RouteManifest manifest_;
  File keyframes_;
  FileLock writing_;
  std::uint64_t file_size_;
  std::int64_t count_ = 0;
  bool finished_ = false;
};

}  // namespace semvtr::detail
