// manifest.json as the route store reads it (storage/src/detail/manifest_json.hpp): only
// StoreError(corrupt) escapes, and a manifest read is written and read back unchanged.

#include "detail/manifest_json.hpp"
#include "fuzz_support.hpp"

namespace {

using namespace semvtr;

bool same(const RouteManifest& a, const RouteManifest& b) {
  return a.format_version == b.format_version && a.id == b.id && a.name == b.name && a.created_utc == b.created_utc &&
         a.keyframe_count == b.keyframe_count && a.complete == b.complete && a.camera == b.camera &&
         a.config == b.config && a.metadata == b.metadata;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  RouteManifest m;
  try {
    m = detail::manifest_from_text(text, "fuzz/manifest.json");
  } catch (const StoreError& e) {
    FUZZ_CHECK(e.kind == StoreError::Kind::corrupt);
    return 0;
  }
  FUZZ_CHECK(m.keyframe_count >= 0 && m.camera.width_px >= 0 && m.camera.height_px >= 0);
  const std::string written = detail::manifest_to_json(m).dump(2);
  FUZZ_CHECK(same(detail::manifest_from_text(written, "fuzz/manifest.json"), m));
  return 0;
}
