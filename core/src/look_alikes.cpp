#include "semvtr/core/look_alikes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace semvtr {
namespace {

// The classes a scene holds two or more objects of, ascending.
std::vector<int> repeated_classes(const Scene& scene) {
  std::vector<int> ids;
  for (const auto& d : scene.objects) ids.push_back(d.class_id);
  std::sort(ids.begin(), ids.end());
  std::vector<int> out;
  for (std::size_t i = 1; i < ids.size(); ++i)
    if (ids[i] == ids[i - 1] && (out.empty() || out.back() != ids[i])) out.push_back(ids[i]);
  return out;
}

bool near(const std::vector<Keyframe>& keyframes, std::size_t a, std::size_t b, const LookAlikeConfig& config) {
  const auto& ka = keyframes[a].odometer_m;
  const auto& kb = keyframes[b].odometer_m;
  if (ka && kb) return std::abs(*ka - *kb) <= config.reach_m;
  return std::abs(static_cast<long>(a) - static_cast<long>(b)) <= config.reach_keyframes;
}

}  // namespace

std::vector<std::vector<int>> look_alike_classes(const Route& route, const LookAlikeConfig& config) {
  return look_alike_classes(route.keyframes, config);
}

std::vector<std::vector<int>> look_alike_classes(const std::vector<Keyframe>& keyframes,
                                                 const LookAlikeConfig& config) {
  const std::size_t n = keyframes.size();
  std::vector<std::vector<int>> repeated(n), out(n);
  for (std::size_t i = 0; i < n; ++i) repeated[i] = repeated_classes(keyframes[i].scene);
  // Outwards from each keyframe until one is not near: path length and index only grow along it.
  const auto add = [](std::vector<int>& to, const std::vector<int>& from) {
    to.insert(to.end(), from.begin(), from.end());
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i; j < n && near(keyframes, i, j, config); ++j) add(out[i], repeated[j]);
    for (std::size_t j = i; j > 0 && near(keyframes, i, j - 1, config); --j) add(out[i], repeated[j - 1]);
    std::sort(out[i].begin(), out[i].end());
    out[i].erase(std::unique(out[i].begin(), out[i].end()), out[i].end());
  }
  return out;
}

}  // namespace semvtr
