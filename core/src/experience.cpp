#include "semvtr/core/experience.hpp"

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

Experience ExperienceRecorder::experience() const {
  Experience out;
  out.keyframes.resize(placed_.size());
  for (std::size_t k = 0; k < placed_.size(); ++k)
    if (!placed_[k].empty()) out.keyframes[k] = placed_[k][(placed_[k].size() - 1) / 2];
  return out;
}

}  // namespace semvtr
