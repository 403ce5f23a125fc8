#include "semvtr/core/experience.hpp"

#include <algorithm>

#include "semvtr/core/similarity.hpp"

namespace semvtr {

ExperienceRecorder::ExperienceRecorder(std::size_t keyframes, std::size_t experiences)
    : placed_(keyframes), wins_(experiences, 0) {}

void ExperienceRecorder::observe(double t_s, const RepeatStep& step, std::optional<double> heading_rad) {
  if (!step.observation || !step.match || !step.match->localized) return;
  add(step.match->index, step.scene, t_s, heading_rad);
  const int e = step.match->experience;
  if (e >= 0 && static_cast<std::size_t>(e) < wins_.size()) ++wins_[static_cast<std::size_t>(e)];
}

void ExperienceRecorder::add(KeyframeIndex matched, const Scene& scene, double t_s, std::optional<double> heading_rad) {
  if (matched.value < 0 || static_cast<std::size_t>(matched.value) >= placed_.size() || scene.objects.empty()) return;
  Keyframe k;
  k.scene = scene;
  k.timestamp_s = t_s;
  k.heading_rad = heading_rad;
  placed_[static_cast<std::size_t>(matched.value)].push_back(std::move(k));
}

std::size_t ExperienceRecorder::matched() const {
  std::size_t n = 0;
  for (const auto& p : placed_) n += p.empty() ? 0 : 1;
  return n;
}

namespace {

// One keyframe per taught keyframe: the middle observation placed there, else empty.
Experience middle_of(const std::vector<std::vector<Keyframe>>& placed) {
  Experience out;
  out.keyframes.resize(placed.size());
  for (std::size_t k = 0; k < placed.size(); ++k)
    if (!placed[k].empty()) out.keyframes[k] = placed[k][(placed[k].size() - 1) / 2];
  return out;
}

float median(std::vector<float> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Moves every box of `scene` by the median offset of its paired objects from their taught boxes.
void shift_to(Scene& scene, const Scene& taught, const std::vector<ObjectMatch>& pairs) {
  if (pairs.empty()) return;
  std::vector<float> dx, dy;
  for (const ObjectMatch& p : pairs) {
    const Box& now = scene.objects[static_cast<std::size_t>(p.current)].box;
    const Box& then = taught.objects[static_cast<std::size_t>(p.taught)].box;
    dx.push_back(then.center_x() - now.center_x());
    dy.push_back(then.center_y() - now.center_y());
  }
  const float x = median(std::move(dx)), y = median(std::move(dy));
  for (Detection& d : scene.objects) d.box = {d.box.x1 + x, d.box.y1 + y, d.box.x2 + x, d.box.y2 + y};
}

}  // namespace

Experience ExperienceRecorder::experience() const { return middle_of(placed_); }

Experience ExperienceRecorder::experience(const Route& teach, const SimilarityConfig& similarity, int radius,
                                          bool shift) const {
  if (radius <= 0) return experience();
  const int n = static_cast<int>(std::min(placed_.size(), teach.size()));
  std::vector<std::vector<Keyframe>> placed(placed_.size());
  for (int m = 0; m < static_cast<int>(placed_.size()); ++m)
    for (const Keyframe& observed : placed_[static_cast<std::size_t>(m)]) {
      int best = m;
      SceneMatch match;
      if (m < n) match = match_scenes(observed.scene, teach.keyframes[static_cast<std::size_t>(m)].scene, similarity);
      for (int j = std::max(0, m - radius); j <= std::min(n - 1, m + radius); ++j) {
        SceneMatch here = match_scenes(observed.scene, teach.keyframes[static_cast<std::size_t>(j)].scene, similarity);
        if (here.score > match.score) match = std::move(here), best = j;
      }
      Keyframe aligned = observed;
      if (shift && best < n)
        shift_to(aligned.scene, teach.keyframes[static_cast<std::size_t>(best)].scene, match.pairs);
      placed[static_cast<std::size_t>(best)].push_back(std::move(aligned));
    }
  for (auto& p : placed)
    std::stable_sort(p.begin(), p.end(),
                     [](const Keyframe& a, const Keyframe& b) { return a.timestamp_s < b.timestamp_s; });
  return middle_of(placed);
}

}  // namespace semvtr
