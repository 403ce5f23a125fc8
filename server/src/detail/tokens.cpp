#include "detail/tokens.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "detail/json_codec.hpp"

namespace semvtr::server::detail {

namespace fs = std::filesystem;

std::string_view to_string(Role role) {
  switch (role) {
    case Role::operator_: return "operator";
    case Role::observer: return "observer";
    case Role::none: return "none";
  }
  return "none";
}

std::string random_token() {
  std::random_device random;
  static constexpr char hex[] = "0123456789abcdef";
  std::string token;
  for (int i = 0; i < 8; ++i) {
    std::uint32_t word = random();
    for (int j = 0; j < 8; ++j, word >>= 4) token += hex[word & 15];
  }
  return token;
}

static bool equal_constant_time(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

Role Tokens::role_of(std::string_view token) const {
  if (token.empty()) return Role::none;
  if (equal_constant_time(token, operator_)) return Role::operator_;
  if (equal_constant_time(token, observer_)) return Role::observer;
  return Role::none;
}

[[noreturn]] static void fail_io(const fs::path& path, const char* action) {
  throw std::runtime_error(path.string() + ": cannot " + action + ": " + std::strerror(errno));
}

static void fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail_io(dir, "open");
  const int rc = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  errno = saved;
  if (rc != 0) fail_io(dir, "fsync");
}

// Writes `text` to a fresh temporary file, created 0600 (the tokens are never readable by
// others, not even briefly), flushes it, renames it onto `file` and flushes the folder: a crash
// leaves the old file or the new one, never a torn one.
static void write_private_atomic(const fs::path& file, const fs::path& temp, const std::string& text) {
  ::unlink(temp.c_str());  // a stale one from a crash
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) fail_io(temp, "create");
  const auto abandon = [&](const char* action) {
    const int saved = errno;
    ::close(fd);
    ::unlink(temp.c_str());
    errno = saved;
    fail_io(temp, action);
  };
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) abandon("write");
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) abandon("fsync");
  ::close(fd);
  if (::rename(temp.c_str(), file.c_str()) != 0) {
    const int saved = errno;
    ::unlink(temp.c_str());
    errno = saved;
    fail_io(file, "rename the temporary file onto");
  }
  fsync_dir(file.parent_path());
}

Tokens Tokens::load_or_create(const fs::path& data_dir) {
  Tokens tokens;
  const fs::path dir = data_dir / "server";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  tokens.file_ = dir / "tokens.json";
  const fs::path temp = dir / "tokens.json.tmp";
  if (!fs::exists(tokens.file_)) {
    tokens.operator_ = random_token();
    tokens.observer_ = random_token();
    write_private_atomic(tokens.file_, temp,
                         dump(nlohmann::json{{"operator", tokens.operator_}, {"observer", tokens.observer_}}, 2) + "\n");
    return tokens;
  }
  fs::remove(temp, ec);  // left by a crash before its rename: the tokens file is complete
  struct stat st{};
  if (::stat(tokens.file_.c_str(), &st) == 0 && (st.st_mode & 077) != 0)
    ::chmod(tokens.file_.c_str(), 0600);
  std::ifstream in(tokens.file_);
  std::stringstream text;
  text << in.rdbuf();
  const auto json = nlohmann::json::parse(text.str(), nullptr, false);
  const auto get = [&](const char* key) {
    if (!json.is_object() || !json.contains(key) || !json[key].is_string() ||
        json[key].get<std::string>().size() < 16)
      throw std::runtime_error(tokens.file_.string() + ": '" + key +
                               "' must be a string of at least 16 characters (delete the file to get new tokens)");
    return json[key].get<std::string>();
  };
  tokens.operator_ = get("operator");
  tokens.observer_ = get("observer");
  if (tokens.operator_ == tokens.observer_)
    throw std::runtime_error(tokens.file_.string() + ": the operator and observer tokens must differ");
  return tokens;
}

}  // namespace semvtr::server::detail
