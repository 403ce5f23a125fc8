#pragma once
// The operator and observer tokens, kept in DATA/server/tokens.json with mode 0600.

#include <filesystem>
#include <string>
#include <string_view>

namespace semvtr::server::detail {

enum class Role { none, observer, operator_ };
std::string_view to_string(Role role);

class Tokens {
 public:
  // Reads the tokens file, or creates it with fresh random tokens (0600). A file readable by
  // others is tightened to 0600. Throws std::runtime_error naming the file when it is unusable.
  static Tokens load_or_create(const std::filesystem::path& data_dir);

  Role role_of(std::string_view token) const;  // constant-time comparison
  const std::string& operator_token() const { return operator_; }
  const std::string& observer_token() const { return observer_; }
  const std::filesystem::path& file() const { return file_; }

 private:
  std::string operator_, observer_;
  std::filesystem::path file_;
};

std::string random_token();  // 32 random bytes as hex

}  // namespace semvtr::server::detail
