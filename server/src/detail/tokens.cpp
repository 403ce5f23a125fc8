#include "detail/tokens.hpp"

#include <sys/stat.h>

#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "detail/wire_codec.hpp"
#include "semvtr/storage/durable_file.hpp"

namespace semvtr::server::detail {

namespace fs = std::filesystem;

std::string_view to_string(Role role) {
  switch (role) {
    case Role::operator_:
      return "operator";
    case Role::observer:
      return "observer";
    case Role::none:
      return "none";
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

Tokens Tokens::load_or_create(const fs::path& data_dir) {
  Tokens tokens;
  const fs::path dir = data_dir / "server";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  tokens.file_ = dir / "tokens.json";
  remove_abandoned_temporaries(dir);        // a crash mid-write left the old file or the new, whole
  fs::remove(dir / "tokens.json.tmp", ec);  // the temporary of versions before 2026-12-16
  if (!fs::exists(tokens.file_)) {
    tokens.operator_ = random_token();
    tokens.observer_ = random_token();
    // 0600 from the start: the tokens are never readable by others, not even briefly.
    write_file_durably(tokens.file_,
                       dump(nlohmann::json{{"operator", tokens.operator_}, {"observer", tokens.observer_}}, 2) + "\n",
                       0600);
    return tokens;
  }
  struct stat st {};
  if (::stat(tokens.file_.c_str(), &st) == 0 && (st.st_mode & 077) != 0) ::chmod(tokens.file_.c_str(), 0600);
  std::ifstream in(tokens.file_);
  std::stringstream text;
  text << in.rdbuf();
  const auto json = nlohmann::json::parse(text.str(), nullptr, false);
  const auto get = [&](const char* key) {
    if (!json.is_object() || !json.contains(key) || !json[key].is_string() || json[key].get<std::string>().size() < 16)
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
