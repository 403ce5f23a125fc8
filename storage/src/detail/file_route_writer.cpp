#include "detail/file_route_writer.hpp"

#include <stdexcept>
#include <system_error>

#include "detail/route_layout.hpp"

namespace semvtr::detail {

FileRouteWriter::FileRouteWriter(fs::path route_dir, RouteManifest manifest, File keyframes, FileLock writing)
    : route_dir_(std::move(route_dir)),
      manifest_(std::move(manifest)),
      keyframes_(std::move(keyframes)),
      writing_(std::move(writing)),
      file_size_(kKeyframeFileHeaderSize) {}

void FileRouteWriter::append(const Keyframe& keyframe, const std::vector<std::uint8_t>& jpeg_thumbnail) {
  if (finished_) throw std::logic_error("RouteWriter::append after finish");
  const std::vector<std::uint8_t> record = encode_record(keyframe);  // validates before any write
  if (!jpeg_thumbnail.empty()) write_thumbnail(jpeg_thumbnail);
  keyframes_.append_all(record, file_size_);
  keyframes_.sync();
  file_size_ += record.size();
  ++count_;
}

void FileRouteWriter::write_thumbnail(const std::vector<std::uint8_t>& jpeg) {
  if (jpeg.size() < 2 || jpeg[0] != 0xFF || jpeg[1] != 0xD8)
    throw std::invalid_argument("thumbnail is not a JPEG (it does not start with FF D8)");
  std::error_code ec;
  const bool created = fs::create_directory(thumbs_dir(route_dir_), ec);
  if (ec) throw StoreError(StoreError::Kind::io, thumbs_dir(route_dir_).string() + ": cannot create: " + ec.message());
  if (created) fsync_dir(route_dir_);  // else a power cut may lose thumbs/ and every thumbnail in it
  write_file_atomic(thumb_path(route_dir_, count_), jpeg);
}

// The display name on disk: rename() may have changed it while teaching.
std::string FileRouteWriter::current_name() const {
  try {
    return read_manifest(route_dir_).name;
  } catch (const StoreError& e) {
    if (e.kind != StoreError::Kind::corrupt && e.kind != StoreError::Kind::not_found) throw;
    return manifest_.name;  // finish() rewrites every field, so a damaged manifest is repaired here
  }
}

RouteManifest FileRouteWriter::finish(const nlohmann::json& metadata) {
  if (finished_) throw std::logic_error("RouteWriter::finish called twice");
  if (!metadata.is_object()) throw std::invalid_argument("RouteWriter::finish: metadata must be a JSON object");
  RouteManifest m = manifest_;
  std::error_code ec;
  if (!fs::is_directory(route_dir_, ec))
    throw StoreError(StoreError::Kind::not_found, route_dir_.string() + ": the route was removed while being taught");
  const FileLock lock = FileLock::exclusive(route_dir_);  // a rename meanwhile waits, then keeps our count
  m.name = current_name();
  m.keyframe_count = count_;
  m.complete = true;
  m.metadata.update(metadata);
  write_manifest(route_dir_, m);
  finished_ = true;
  manifest_ = m;
  return m;
}

}  // namespace semvtr::detail
