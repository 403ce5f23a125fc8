#include <stdexcept>

#include <nlohmann/json.hpp>

#include "detail/builtin_worlds.hpp"
#include "semvtr/drone/world.hpp"

namespace semvtr {

std::vector<std::string> builtin_world_names() {
  std::vector<std::string> names;
  for (const auto& w : detail::builtin_world_texts()) names.emplace_back(w.name);
  return names;
}

World builtin_world(const std::string& name) {
  for (const auto& w : detail::builtin_world_texts())
    if (w.name == name) return parse_world(nlohmann::json::parse(w.json), "builtin:" + name);
  std::string known;
  for (const std::string& n : builtin_world_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("no built-in world named \"" + name + "\" (built in: " + known +
                              "; a world file needs a '/' or the .json ending)");
}

World default_world() { return builtin_world("sfu-arena"); }

}  // namespace semvtr
