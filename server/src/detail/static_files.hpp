#pragma once
// Static files from web/: MIME types by extension, no way out of the folder.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace semvtr::server::detail {

// Decodes %XX escapes; empty on a malformed escape or an encoded NUL or slash.
std::optional<std::string> percent_decode(std::string_view text);
std::string_view mime_type(const std::filesystem::path& file);

struct StaticFile {
  std::string content_type;
  std::string body;
};

// The file for URL path `path` (still percent-encoded) under `root`: "/" and folders give
// their index.html. Empty for anything missing, any ".." or "." segment (decoded or not), a
// backslash, or a symlink leading out of `root`.
std::optional<StaticFile> read_static(const std::filesystem::path& root, std::string_view path);

}  // namespace semvtr::server::detail
