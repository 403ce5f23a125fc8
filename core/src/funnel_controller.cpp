#include "semvtr/core/funnel_controller.hpp"

#include "semvtr/core/angles.hpp"
#include "semvtr/core/camera_geometry.hpp"
#include "semvtr/core/look_alikes.hpp"

#include <algorithm>
#include <cmath>

namespace semvtr {

double funnel_landmark(double c, double d, double gain) {
  const double phi = (c - d) / std::sqrt(2.0);
  if (c > 0 && c > d) return gain * std::min(c, phi);
  if (c < 0 && c < d) return gain * std::max(c, phi);
  return 0.0;
}

double funnel_object(const Box& now, const Box& taught, double image_width, double gain) {
  const auto x = [image_width](double u) { return u / image_width - 0.5; };
  return (funnel_landmark(x(now.x1), x(taught.x1), gain) +
          funnel_landmark(x(now.center_x()), x(taught.center_x()), gain) +
          funnel_landmark(x(now.x2), x(taught.x2), gain)) /
         3.0;
}

std::optional<double> turn_to_heading_ahead(const Route& route, KeyframeIndex matched, int lead,
                                            std::optional<double> heading_rad) {
  if (route.keyframes.empty() || !heading_rad) return std::nullopt;
  const int last = static_cast<int>(route.size()) - 1;
  const auto& taught = route.at(KeyframeIndex{std::clamp(matched.value + lead, 0, last)}).heading_rad;
  if (!taught) return std::nullopt;
  return heading_turn(*taught, *heading_rad);
}

namespace {

double image_width(const Route& route) { return route.camera.width_px > 0 ? route.camera.width_px : 1.0; }
double image_height(const Route& route) { return route.camera.height_px > 0 ? route.camera.height_px : 1.0; }

// theta_image(a, b): mean funnel response of the objects of `a` matched with those of `b`, paired
// as `pairing` (a's objects, in order, as seen from elsewhere) lines up with b.
double scene_theta(const Scene& a, const Scene& pairing, const Scene& b, const Route& route, const ControllerConfig& cc,
                   const SimilarityConfig& sc, int keyframe, int* matched,
                   std::vector<ObjectContribution>* explanation) {
  const SceneMatch m = match_scenes(pairing, b, sc);
  double sum = 0;
  const double w = image_width(route), h = image_height(route);
  for (const auto& p : m.pairs) {
    const Box& now = a.objects[static_cast<std::size_t>(p.current)].box;
    const Box& taught = b.objects[static_cast<std::size_t>(p.taught)].box;
    const double theta = funnel_object(now, taught, w, cc.gain);
    sum += theta;
    if (explanation)
      explanation->push_back({p.current, keyframe, p.taught, theta, (now.center_y() - taught.center_y()) / h,
                              (now.center_x() - taught.center_x()) / w});
  }
  if (matched) *matched = static_cast<int>(m.pairs.size());
  return m.pairs.empty() ? 0.0 : sum / static_cast<double>(m.pairs.size());
}

// Keyframe i's scene completed by the objects its neighbours (nearest first, up to `reach` either
// side) saw and it missed, of those taught (or seen, in an experience) facing within max_turn of it.
Scene completed_scene(const std::vector<Keyframe>& kf, int i, int reach, double max_turn_rad) {
  const Keyframe& base = kf[static_cast<std::size_t>(i)];
  std::vector<const Scene*> others;
  for (int d = 1; d <= reach; ++d)
    for (int j : {i - d, i + d}) {
      if (j < 0 || j >= static_cast<int>(kf.size())) continue;
      const Keyframe& other = kf[static_cast<std::size_t>(j)];
      if (base.heading_rad && other.heading_rad &&
          std::abs(heading_turn(*other.heading_rad, *base.heading_rad)) <= max_turn_rad)
        others.push_back(&other.scene);
    }
  return merge_scenes(base.scene, others);
}

}  // namespace

FunnelController::FunnelController(std::shared_ptr<const Route> route, ControllerConfig controller,
                                   SimilarityConfig similarity, CameraLens lens)
    : route_(std::move(route)), config_(controller), similarity_(similarity), lens_(lens) {
  const auto& kf = route_->keyframes;
  virtual_prefix_.assign(kf.size() + 1, 0.0);
  virtual_count_.assign(kf.size() + 1, 0);
  for (std::size_t i = 0; i + 1 < kf.size(); ++i) {
    int matched = 0;
    const double t = scene_theta(kf[i].scene, kf[i].scene, kf[i + 1].scene, *route_, config_, similarity_,
                                 static_cast<int>(i), &matched, nullptr);
    virtual_prefix_[i + 1] = virtual_prefix_[i] + t;
    virtual_count_[i + 1] = virtual_count_[i] + (matched > 0 ? 1 : 0);
  }
  lateral_reference_ = lateral_references(kf);
  if (config_.lateral_lone_away_from_look_alikes)
    look_alikes_ = look_alike_classes(*route_, config_.lateral_look_alikes);
  if (!config_.lateral_from_experience) return;
  for (const Experience& e : route_->experiences)
    experience_reference_.push_back(
        {lateral_references(e.keyframes), config_.lateral_lone_away_from_look_alikes
                                              ? look_alike_classes(e.keyframes, config_.lateral_look_alikes)
                                              : std::vector<std::vector<int>>{}});
}

std::vector<Scene> FunnelController::lateral_references(const std::vector<Keyframe>& keyframes) const {
  std::vector<Scene> out;
  out.reserve(keyframes.size());
  for (std::size_t i = 0; i < keyframes.size(); ++i)
    out.push_back(completed_scene(keyframes, static_cast<int>(i), config_.lateral_reference_keyframes,
                                  deg_to_rad(config_.lateral_reference_max_turn_deg)));
  return out;
}

bool FunnelController::in_compare_window(const Keyframe& keyframe, std::optional<double> heading_rad,
                                         const Keyframe& matched) const {
  return faces_within(heading_rad, keyframe.heading_rad, config_.compare_max_heading_difference_deg) &&
         faces_within(matched.heading_rad, keyframe.heading_rad, config_.compare_max_turn_from_match_deg);
}

double FunnelController::image_theta(const Scene& current, KeyframeIndex i, int* matched_objects,
                                     std::vector<ObjectContribution>* explanation,
                                     std::optional<double> heading_rad) const {
  const Keyframe& keyframe = route_->at(i);
  const double turn = heading_rad && keyframe.heading_rad ? heading_turn(*keyframe.heading_rad, *heading_rad) : 0.0;
  if (!config_.pair_turned || turn == 0.0)
    return scene_theta(current, current, keyframe.scene, *route_, config_, similarity_, i.value, matched_objects,
                       explanation);
  const Scene turned = turned_view(current, turn, route_->camera, lens_);
  return scene_theta(current, turned, keyframe.scene, *route_, config_, similarity_, i.value, matched_objects,
                     explanation);
}

double FunnelController::virtual_theta(KeyframeIndex matched) const {
  const int n = static_cast<int>(route_->size());
  const int a = std::clamp(matched.value, 0, std::max(0, n - 1));
  const int b = std::clamp(matched.value + config_.lookahead_window, 0, std::max(0, n - 1));
  int steps = virtual_count_[static_cast<std::size_t>(b)] - virtual_count_[static_cast<std::size_t>(a)];
  // The taught path turns no more after its end: near it a mean over the few steps left is the
  // box noise of the keyframes taught while the teach slowed to a stop.
  if (config_.lookahead_straight_past_end) steps += std::max(0, matched.value + config_.lookahead_window - (n - 1));
  if (steps <= 0) return 0.0;
  return (virtual_prefix_[static_cast<std::size_t>(b)] - virtual_prefix_[static_cast<std::size_t>(a)]) / steps;
}

ControlOutput FunnelController::control(const Scene& current, KeyframeIndex matched, const VehicleState& vehicle,
                                        int experience) const {
  ControlOutput out;
  out.localized = true;
  const int n = static_cast<int>(route_->size());
  double sum = 0, vertical = 0;
  int vertical_count = 0;
  for (int i = matched.value; i < std::min(n, matched.value + config_.compare_window); ++i) {
    if (i != matched.value &&
        !in_compare_window(route_->at(KeyframeIndex{i}), vehicle.heading_rad, route_->at(matched)))
      continue;
    int m = 0;
    auto* explain = i == matched.value ? &out.explanation : nullptr;
    // The matched keyframe was taught facing about as the drone faces now: paired as seen, so the
    // compass's few degrees between the two flights do not move its pairs.
    const auto heading = i == matched.value ? std::nullopt : vehicle.heading_rad;
    const double t = image_theta(current, KeyframeIndex{i}, &m, explain, heading);
    if (m == 0) continue;
    sum += t;
    ++out.funnel_keyframes;
  }
  for (const auto& e : out.explanation) vertical += e.vertical, ++vertical_count;
  out.theta_funnel = out.funnel_keyframes > 0 ? sum / out.funnel_keyframes : 0.0;
  out.theta_virtual = virtual_theta(matched);
  const double a = out.funnel_keyframes > 0 ? config_.funnel_weight : 0.0;
  out.theta_total = a * out.theta_funnel + (1.0 - a) * out.theta_virtual;
  if (config_.heading_gain > 0)
    if (const auto turn = turn_to_heading_ahead(*route_, matched, config_.heading_lead_keyframes, vehicle.heading_rad))
      out.theta_total -= config_.heading_gain * *turn;
  out.vertical_error = vertical_count > 0 ? vertical / vertical_count : 0.0;

  const double yaw = std::clamp(-out.theta_total, -config_.max_yaw, config_.max_yaw);
  const bool on_course = std::abs(out.theta_total) < config_.yaw_deadband;
  if (config_.decouple) {
    out.command.forward = on_course ? config_.forward_speed : 0.0;
    out.command.yaw_rate = on_course ? 0.0 : yaw;
  } else {
    // Coupled: slow down in proportion to the heading error, always correct it.
    const double slow = std::clamp(1.0 - std::abs(out.theta_total) / std::max(1e-9, config_.max_yaw), 0.0, 1.0);
    out.command.forward = config_.forward_speed * slow;
    out.command.yaw_rate = yaw;
  }
  out.lateral = lateral_offset(current, matched, vehicle, experience, out.lateral_experience);
  if (config_.lateral_control && out.lateral.valid)
    out.command.lateral =
        std::clamp(config_.lateral_gain * out.lateral.right_m, -config_.max_lateral, config_.max_lateral);
  const auto& taught_altitude = route_->at(matched).altitude_m;
  if (config_.altitude_hold && vehicle.altitude_m && taught_altitude)
    out.command.vertical = std::clamp(config_.altitude_hold_gain * (*taught_altitude - *vehicle.altitude_m), -0.5, 0.5);
  else if (config_.altitude_control && vertical_count > 0)
    out.command.vertical = std::clamp(-config_.altitude_gain * out.vertical_error, -0.5, 0.5);
  return out;
}

namespace {

// The offset from one reference scene seen from `keyframe` (its heading and altitude).
LateralOffset offset_from(const Scene& current, const Scene& reference, const Keyframe& keyframe,
                          const std::vector<std::vector<int>>& look_alikes, std::size_t i, const VehicleState& vehicle,
                          const Route& route, const CameraLens& lens, const ControllerConfig& config) {
  if (!vehicle.heading_rad || !keyframe.heading_rad) return {};  // a turn and a displacement look alike
  return estimate_lateral_offset(current, reference, route.camera, lens, *vehicle.heading_rad - *keyframe.heading_rad,
                                 config.lateral_offset, view_heights(lens, vehicle.altitude_m, keyframe.altitude_m),
                                 look_alikes.empty() ? std::span<const int>{} : std::span<const int>{look_alikes[i]});
}

}  // namespace

LateralOffset FunnelController::lateral_offset(const Scene& current, KeyframeIndex matched, const VehicleState& vehicle,
                                               int experience, int& source) const {
  const auto i = static_cast<std::size_t>(matched.value);
  source = -1;
  const LateralOffset taught = offset_from(current, lateral_reference_[i], route_->at(matched), look_alikes_, i,
                                           vehicle, *route_, lens_, config_);
  if (taught.valid || experience < 0 || static_cast<std::size_t>(experience) >= experience_reference_.size())
    return taught;
  const auto e = static_cast<std::size_t>(experience);
  const ExperienceReference& ref = experience_reference_[e];
  if (i >= ref.scenes.size()) return taught;  // an experience always has the route's keyframes; a damaged one may not
  const LateralOffset seen = offset_from(current, ref.scenes[i], route_->experiences[e].keyframes[i], ref.look_alikes,
                                         i, vehicle, *route_, lens_, config_);
  if (!seen.valid) return taught;
  source = experience;
  return seen;
}

ControlOutput FunnelController::search() const {
  ControlOutput out;
  out.command.yaw_rate = config_.search_yaw;
  return out;
}

}  // namespace semvtr
