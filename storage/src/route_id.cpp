// Route id rules and deriving a fresh id from a display name.

#include <algorithm>
#include <cctype>

#include "detail/route_layout.hpp"

namespace semvtr {

bool is_valid_route_id(const std::string& id) {
  if (id.empty() || id.size() > kMaxRouteIdLength || id.front() == '.') return false;
  if (id.find("..") != std::string::npos) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return (u < 0x80 && std::isalnum(u)) || c == '_' || c == '-' || c == '.';
  });
}

namespace detail {

// Lower-case ASCII letters and digits kept, every other run of characters becomes one '-'.
std::string slug(const std::string& name, std::size_t max_length) {
  std::string out;
  for (char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x80 && std::isalnum(u)) {
      out.push_back(static_cast<char>(std::tolower(u)));
    } else if (!out.empty() && out.back() != '-') {
      out.push_back('-');
    }
  }
  if (out.size() > max_length) out.resize(max_length);
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? "route" : out;
}

}  // namespace detail
}  // namespace semvtr
