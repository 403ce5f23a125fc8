#include "detail/static_files.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <unordered_map>

namespace semvtr::server::detail {

namespace fs = std::filesystem;

std::optional<std::string> percent_decode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  const auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '%') {
      out += text[i];
      continue;
    }
    if (i + 2 >= text.size()) return std::nullopt;
    const int hi = hex(text[i + 1]), lo = hex(text[i + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    const char c = static_cast<char>(hi * 16 + lo);
    if (c == '\0' || c == '/') return std::nullopt;  // an encoded slash would hide a segment
    out += c;
    i += 2;
  }
  return out;
}

std::string_view mime_type(const fs::path& file) {
  static const std::unordered_map<std::string, std::string_view> types = {{".html", "text/html; charset=utf-8"},
                                                                          {".htm", "text/html; charset=utf-8"},
                                                                          {".js", "text/javascript; charset=utf-8"},
                                                                          {".mjs", "text/javascript; charset=utf-8"},
                                                                          {".css", "text/css; charset=utf-8"},
                                                                          {".json", "application/json"},
                                                                          {".map", "application/json"},
                                                                          {".webmanifest", "application/manifest+json"},
                                                                          {".svg", "image/svg+xml"},
                                                                          {".png", "image/png"},
                                                                          {".jpg", "image/jpeg"},
                                                                          {".jpeg", "image/jpeg"},
                                                                          {".gif", "image/gif"},
                                                                          {".webp", "image/webp"},
                                                                          {".ico", "image/x-icon"},
                                                                          {".woff", "font/woff"},
                                                                          {".woff2", "font/woff2"},
                                                                          {".ttf", "font/ttf"},
                                                                          {".txt", "text/plain; charset=utf-8"},
                                                                          {".wasm", "application/wasm"}};
  const auto it = types.find(file.extension().string());
  return it == types.end() ? "application/octet-stream" : it->second;
}

std::optional<StaticFile> read_static(const fs::path& root, std::string_view path) {
  const auto decoded = percent_decode(path);
  if (!decoded || decoded->empty() || decoded->front() != '/') return std::nullopt;
  if (decoded->find('\\') != std::string::npos) return std::nullopt;
  fs::path relative;
  std::size_t begin = 1;
  while (begin <= decoded->size()) {
    const std::size_t end = std::min(decoded->find('/', begin), decoded->size());
    const std::string segment = decoded->substr(begin, end - begin);
    if (segment == ".." || segment == ".") return std::nullopt;
    if (!segment.empty()) relative /= segment;
    begin = end + 1;
  }
  std::error_code ec;
  const fs::path base = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  fs::path file = base / relative;
  if (fs::is_directory(file, ec)) file /= "index.html";
  const fs::path real = fs::canonical(file, ec);  // resolves symlinks
  if (ec || !fs::is_regular_file(real, ec)) return std::nullopt;
  const auto [b, r] = std::mismatch(base.begin(), base.end(), real.begin(), real.end());
  if (b != base.end()) return std::nullopt;  // a symlink out of the folder
  std::ifstream in(real, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream body;
  body << in.rdbuf();
  return StaticFile{std::string(mime_type(real)), body.str()};
}

}  // namespace semvtr::server::detail
