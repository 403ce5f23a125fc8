#include "semvtr/core/mission.hpp"

#include <bit>
#include <cmath>

#include <stdexcept>

#include "semvtr/core/look_alikes.hpp"

namespace semvtr {

std::string_view to_string(MissionState state) {
  switch (state) {
    case MissionState::idle:
      return "idle";
    case MissionState::teaching:
      return "teaching";
    case MissionState::relocalizing:
      return "relocalizing";
    case MissionState::repeating:
      return "repeating";
    case MissionState::finished:
      return "finished";
    case MissionState::aborted:
      return "aborted";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------
TeachRecorder::TeachRecorder(std::string name, CameraSize camera, const Config& config)
    : config_(config), labels_(config.labels), odometer_(config.mission.odometer_turn_m_per_rad) {
  route_.name = std::move(name);
  route_.camera = camera;
}

std::optional<Keyframe> TeachRecorder::observe(double t_s, const std::vector<Detection>& detections,
                                               const VehicleState& vehicle) {
  if (!start_s_) start_s_ = t_s;
  odometer_.advance(t_s, vehicle);
  // Every frame votes, keyframe or not: the names follow the objects between keyframes.
  Scene scene = labels_.update(filter_detections(detections, config_.filter));
  if (last_keyframe_s_ && t_s - *last_keyframe_s_ < config_.mission.keyframe_interval_s - 1e-9) return std::nullopt;
  if (static_cast<int>(scene.objects.size()) < config_.mission.min_objects_per_keyframe) return std::nullopt;
  last_keyframe_s_ = t_s;
  Keyframe kf{std::move(scene),    t_s - *start_s_,    vehicle.T_world_body,
              vehicle.heading_rad, vehicle.altitude_m, odometer_.path_m()};
  route_.keyframes.push_back(kf);
  return kf;
}

std::vector<BlindStretch> blind_stretches(const Route& route, const MissionConfig& config) {
  const double gap = config.blind_gap_keyframes * config.keyframe_interval_s;
  std::vector<BlindStretch> runs;
  const auto& kf = route.keyframes;
  for (std::size_t i = 0; i + 1 < kf.size(); ++i) {
    const double from = kf[i].timestamp_s, to = kf[i + 1].timestamp_s;
    if (to - from <= gap) continue;
    if (!runs.empty() && from - runs.back().to_s <= gap)
      runs.back().to_s = to;  // one quick pair between
    else
      runs.push_back({KeyframeIndex{static_cast<std::int32_t>(i)}, from, to});
  }
  std::erase_if(runs, [&](const BlindStretch& b) { return b.to_s - b.from_s < config.blind_min_s; });
  return runs;
}

// ---------------------------------------------------------------------------------------------
namespace {

// The last keyframe, its boxes steadied over the last end_reference_keyframes, with the objects
// the detector missed there but saw in the rest of the end zone (taught a few centimetres
// earlier): one object, moved or turned, then cannot end a route.
Scene end_scene(const Route& route, const Config& config) {
  if (route.keyframes.empty()) throw std::invalid_argument("cannot repeat a route with no keyframes");
  const int n = static_cast<int>(route.size());
  auto before = [&](int count) {
    std::vector<const Scene*> scenes;
    for (int i = n - 2; i >= std::max(0, n - count); --i)
      scenes.push_back(&route.keyframes[static_cast<std::size_t>(i)].scene);
    return scenes;
  };
  const Scene& last = route.keyframes.back().scene;
  return merge_scenes(median_boxes(last, before(config.mission.end_reference_keyframes)),
                      before(config.mission.end_keyframes));
}

// Whether the route saw look-alikes near its end: two objects of one class in a keyframe there.
bool end_has_look_alikes(const Route& route, const Config& config) {
  return !look_alike_classes(route, config.controller.lateral_look_alikes).back().empty();
}

// Whether the end counts only with a lateral estimate: the route saw look-alikes near its end.
bool end_needs_lateral(bool look_alikes, const MissionConfig& mission) {
  return look_alikes && mission.end_lateral_at_look_alikes && mission.end_max_lateral_m > 0;
}

}  // namespace

Repeater::Repeater(std::shared_ptr<const Route> route, const Config& config)
    : route_(std::move(route)),
      config_(config),
      blind_(blind_stretches(*route_, config.mission)),
      end_scene_(end_scene(*route_, config)),
      end_look_alikes_(end_has_look_alikes(*route_, config)),
      end_needs_lateral_(end_needs_lateral(end_look_alikes_, config.mission)),
      matcher_(route_, config.matcher, config.similarity, config.lens, config.mission.odometer_turn_m_per_rad),
      controller_(route_, config.controller, config.similarity, config.lens),
      flicker_(config.flicker),
      labels_(config.labels),
      odometer_(config.mission.odometer_turn_m_per_rad),
      flown_(0.0),
      end_trend_(config.mission.end_trend),
      compass_(config.mission.compass_bias),
      to_end_m_(config.mission.end_blind_max_m > 0 ? taught_path_to_end(*route_, config.mission.odometer_turn_m_per_rad)
                                                   : std::vector<double>{}) {}

double Repeater::progress() const {
  if (!keyframe_ || route_->size() < 2) return state_ == MissionState::finished ? 1.0 : 0.0;
  if (state_ == MissionState::finished) return 1.0;
  return static_cast<double>(keyframe_->value) / static_cast<double>(route_->size() - 1);
}

// The keyframe the controller steers by: the match, held back to the path flown when it leads it
// (by distance, or round a turn the path flown, or the translation flown, has not reached).
KeyframeIndex Repeater::steered() const {
  const double lead = config_.mission.steer_max_lead_m;
  const KeyframeIndex held = lead > 0 ? matcher_.held_to_path(*keyframe_, lead) : *keyframe_;
  return matcher_.held_in_turn(matcher_.held_before_turn(held, config_.mission.steer_turn_gate_deg));
}

// Whether the end's objects look their taught size (the lower median of the matched pairs' size
// ratios), counted in consecutive observations, once matched near the end and facing its way; a
// view in which no object can tell (none matched, or all cut off by the image) does not.
void Repeater::measure_end_size(const MatchResult& match, const Scene& scene, const VehicleState& vehicle,
                                std::optional<double>& scale) {
  const auto& mission = config_.mission;
  const int n = static_cast<int>(route_->size());
  const int reach = std::max(mission.end_keyframes, mission.end_hold ? mission.end_hold_keyframes : 0);
  const bool near =
      match.localized && match.index.value >= n - reach && facing_as_taught(KeyframeIndex{n - 1}, vehicle.heading_rad);
  if (!near || mission.end_min_scale <= 0) {
    scale_seen_ = 0;
    at_end_size_ = false;
    // Matched elsewhere (or facing away) the trend is of another place; blind, it carries on.
    if (match.localized) end_trend_.clear();
    return;
  }
  const auto heights = view_heights(config_.lens, vehicle.altitude_m, route_->keyframes.back().altitude_m);
  scale = median_scale_ratio(scene, end_scene_, route_->camera, config_.similarity,
                             config_.controller.lateral_offset.border_px, heights,
                             mission.end_scale_position_fraction * route_->camera.width_px);
  // A view that shows none of the end's objects says nothing of their size: a real network
  // misses them now and then, and dropping the hold then let the drone fly on past the end.
  if (!scale) return;
  if (const auto flown = flown_.path_m()) end_trend_.add(*flown, *scale);
  at_end_size_ = *scale >= mission.end_min_scale;
  scale_seen_ = (scale_seen_ << 1) | (at_end_size_ ? 1u : 0u);  // one noisy frame can show the size
}

// The end counts only after several consecutive observations in the end zone, never going
// back, reached from just before it (not by a jump to a look-alike place), and once the end's
// objects have grown to their taught size.
bool Repeater::end_confirmed(const MatchResult& match, bool trend_at_end) {
  const int zone = static_cast<int>(route_->size()) - config_.mission.end_keyframes;
  const int i = match.index.value;
  // By the path flown since the recent matches the drone may be in the zone while one match
  // jitters out of it: that match does not break the streak.
  const auto along = matcher_.along_track();
  const bool in_zone = i >= zone || (along && *along >= zone);
  if (match.localized && !in_zone) last_before_end_ = i;
  if (!match.localized || !in_zone) {
    end_streak_ = 0;
    return false;
  }
  // Progress is monotonic at the zone's resolution: jitter inside the zone is not going back.
  if (end_streak_ == 0 && last_before_end_ < zone - config_.mission.end_approach_keyframes) return false;
  ++end_streak_;
  if (end_streak_ < config_.mission.end_confirm_frames) return false;
  const auto& mission = config_.mission;
  // Look-alikes at the end pair with the end's objects short of it and read its size there now
  // and then: more readings must agree.
  const int extra = end_look_alikes_ ? mission.end_look_alike_extra_frames : 0;
  const int frames = mission.end_scale_frames + extra;
  const int last = std::max(mission.end_scale_window + extra, frames);
  const std::uint32_t window = last >= 32 ? ~0u : (1u << last) - 1u;
  return mission.end_min_scale <= 0 || std::popcount(scale_seen_ & window) >= frames || trend_at_end;
}

// The path flown has reached where the end's size trend puts the end, facing its way and on the path.
bool Repeater::trend_at_end(const VehicleState& vehicle) const {
  const auto flown = flown_.path_m();
  return flown && end_trend_.reached(*flown) &&
         facing_as_taught(KeyframeIndex{static_cast<std::int32_t>(route_->size()) - 1}, vehicle.heading_rad) &&
         !beside_the_path();
}

// The end is only where we are if the camera faces the way it was taught there (both headings
// known); a look-alike of it elsewhere on the route was usually seen facing another way.
bool Repeater::facing_as_taught(KeyframeIndex i, std::optional<double> heading_rad) const {
  return faces_within(heading_rad, route_->at(i).heading_rad, config_.mission.max_heading_difference_deg);
}

// The last lateral offset the view gave puts the drone farther than allowed beside the taught path,
// or gave none where the end has look-alikes (one of two look-alikes in view says nothing of it).
bool Repeater::beside_the_path() const {
  const double limit = config_.mission.end_max_lateral_m;
  if (limit <= 0) return false;
  return last_lateral_.valid ? std::abs(last_lateral_.right_m) > limit : end_needs_lateral_;
}

// While it searches the drone should stay where it is: with its own velocity estimate, command
// the opposite of its velocity and of how far it has moved since the search began (drift would
// otherwise carry it into a wall it cannot see).
namespace {
void hold_still(VelocityCommand& command, const VehicleState& vehicle, const WorldVelocity& moved,
                const MissionConfig& mission) {
  if (mission.search_hold_gain <= 0 || !vehicle.v_world || !vehicle.heading_rad) return;
  const double c = std::cos(*vehicle.heading_rad), s = std::sin(*vehicle.heading_rad);
  const double x = vehicle.v_world->x + mission.search_hold_position_gain * moved.x;
  const double y = vehicle.v_world->y + mission.search_hold_position_gain * moved.y;
  command.forward = std::clamp(-mission.search_hold_gain * (c * x + s * y), -1.0, 1.0);
  command.lateral = std::clamp(-mission.search_hold_gain * (-s * x + c * y), -1.0, 1.0);
}
}  // namespace

// Not localized: rotate on the spot, unless the headings are known and the drone is where the
// relocalization prior expects it: just lost on the way, or just started (the operator puts it
// near the route's start). Then first face the way the route went on from there: the views the
// matcher needs are that way, and a look-alike seen from elsewhere on the route is not.
ControlOutput Repeater::search_control(double t_s, const VehicleState& vehicle) const {
  const auto& mission = config_.mission;
  const bool started = !last_localized_s_ && mission.recover_at_start;
  const double since = last_localized_s_ ? t_s - *last_localized_s_ - lost_allowance_s() : t_s - *start_s_;
  std::optional<double> turn;
  if (mission.recover_s > 0 && (keyframe_ || started) && since <= mission.recover_s)
    turn = turn_to_heading_ahead(*route_, keyframe_.value_or(KeyframeIndex{0}), mission.recover_lead_keyframes,
                                 vehicle.heading_rad);
  ControlOutput out = controller_.search();
  const double limit = config_.controller.max_yaw;
  if (turn) out.command.yaw_rate = std::clamp(mission.recover_yaw_gain * *turn, -limit, limit);
  hold_still(out.command, vehicle, moved_, mission);
  return out;
}

// Never localized yet, and still turning to face the way the route leaves its start.
bool Repeater::turning_at_start(double t_s, const VehicleState& vehicle) const {
  const auto& mission = config_.mission;
  if (last_localized_s_ || !mission.recover_at_start || mission.recover_s <= 0 || mission.start_settle_deg <= 0 ||
      !start_s_ || t_s - *start_s_ > mission.recover_s)
    return false;
  const auto turn =
      turn_to_heading_ahead(*route_, KeyframeIndex{0}, mission.recover_lead_keyframes, vehicle.heading_rad);
  return turn && std::abs(*turn) > deg_to_rad(mission.start_settle_deg);
}

// How far the vehicle has moved (its own velocity, integrated) since it last was localized.
void Repeater::track_search_drift(double t_s, const VehicleState& vehicle, bool localized) {
  if (localized || !vehicle.v_world) {
    moved_ = {};
  } else if (last_frame_s_) {
    const double dt = std::clamp(t_s - *last_frame_s_, 0.0, 0.5);
    moved_.x += vehicle.v_world->x * dt;
    moved_.y += vehicle.v_world->y * dt;
  }
  last_frame_s_ = t_s;
}

// How long a repeat may go unlocalized before it searches: lost_timeout_s, or near a blind
// stretch as long as the teach took over it (MissionConfig::bridge_factor).
double Repeater::lost_allowance_s() const {
  const auto& m = config_.mission;
  double allowance = m.lost_timeout_s;
  if (!keyframe_ || m.bridge_factor <= 0 || !track_start_s_ || !last_localized_s_ ||
      *last_localized_s_ - *track_start_s_ < m.bridge_track_s)
    return allowance;
  // Seeing nothing, the matcher's line runs on for up to a window at its fastest velocity.
  const int run_on = static_cast<int>(std::ceil(config_.matcher.window * config_.matcher.velocity_max));
  for (const BlindStretch& b : blind_)
    if (keyframe_->value >= b.after.value - m.bridge_keyframes &&
        keyframe_->value <= b.after.value + m.bridge_keyframes + run_on)
      allowance = std::max(allowance, std::min(m.bridge_max_s, m.bridge_factor * (b.to_s - b.from_s)));
  return allowance;
}

RepeatStep Repeater::finish(RepeatStep step, std::string event) {
  state_ = MissionState::finished;
  step.state = state_;
  step.command = VelocityCommand::hover();
  step.event = std::move(event);
  return step;
}

RepeatStep Repeater::observe(double t_s, const std::vector<Detection>& detections, const VehicleState& reported) {
  // Everything but the odometer reads the heading in the teach's compass (the bias as learnt so
  // far changes, and the odometer would count each change as a turn).
  VehicleState vehicle = reported;
  vehicle.heading_rad = compass_.correct(reported.heading_rad);
  RepeatStep step;
  step.compass_bias_rad = compass_.value();
  step.scene = labels_.update(filter_detections(detections, config_.filter));
  // The funnel lane reads every frame: one object missed there pairs the others differently and
  // the yaw swings, so it gets the objects that stay.
  const Scene steady = flicker_.update(step.scene);
  if (!start_s_) start_s_ = t_s;
  odometer_.advance(t_s, reported);
  flown_.advance(t_s, reported);
  if (state_ == MissionState::finished || state_ == MissionState::aborted) {
    step.state = state_;
    step.keyframe = keyframe_;
    return step;
  }
  const bool observe_now =
      (!last_observation_s_ || t_s - *last_observation_s_ >= config_.mission.keyframe_interval_s - 1e-9) &&
      !turning_at_start(t_s, vehicle);
  if (observe_now) {
    last_observation_s_ = t_s;
    MatchResult m = matcher_.add_observation(step.scene, vehicle.heading_rad, odometer_.path_m(), flown_.path_m());
    step.match = m;
    step.observation = true;
    measure_end_size(m, step.scene, vehicle, step.end_scale);
    note_blind_end(t_s, m, step.scene, vehicle, step.end_scale.has_value());
    // The trend stands in for the end's size only where the view cannot read it (the objects
    // out of the image or unmatched); where it can, the frame-by-frame count decides.
    trend_end_ = !step.end_scale && trend_at_end(vehicle);
    // Blind near the end (its objects out of the image), the trend still tells when it is reached.
    const bool end =
        (end_confirmed(m, trend_end_) && facing_as_taught(m.index, vehicle.heading_rad) && !beside_the_path()) ||
        (!m.localized && trend_end_) || (!step.end_scale && blind_end_reached(vehicle));
    if (m.localized) {
      keyframe_ = m.index;
      last_localized_s_ = t_s;
      if (state_ == MissionState::relocalizing) {
        state_ = MissionState::repeating;
        track_start_s_ = t_s;
        step.event = "localized";
      }
    }
    if (end) {
      step.keyframe = keyframe_;
      step.localized = true;
      return finish(std::move(step), "finished");
    }
  }
  if (!observe_now) step.match = matcher_.last();
  // Localized, or lost only briefly: keep following what the camera sees against the last match.
  const bool localized =
      last_localized_s_ && keyframe_ && (t_s - *last_localized_s_ <= lost_allowance_s() || flying_blind_to_end(t_s));
  if (!localized && state_ == MissionState::repeating) {
    state_ = MissionState::relocalizing;
    step.event = "lost";
  }
  if (!localized && t_s - (last_localized_s_ ? *last_localized_s_ : *start_s_) > config_.mission.search_timeout_s) {
    state_ = MissionState::aborted;
    step.state = state_;
    step.event = "not localized for " + std::to_string(config_.mission.search_timeout_s) + " s";
    return step;
  }
  track_search_drift(t_s, vehicle, localized);
  step.localized = localized;
  step.keyframe = keyframe_;
  const int followed = step.match ? step.match->experience : -1;
  step.control = localized ? controller_.control(steady, steered(), vehicle, followed) : search_control(t_s, vehicle);
  last_lateral_ = step.control.lateral;
  // An experience's headings are its own flight's compass, not the teach's: nothing to learn the bias from.
  if (localized && step.control.lateral_experience < 0) compass_.add(step.control.lateral);
  step.command = step.control.command;
  // Near the end with its objects at their taught size: stay there while it confirms.
  if (localized && (at_end_size_ || trend_end_) && config_.mission.end_hold) step.command.forward = 0.0;
  step.state = state_;
  return step;
}

// ---------------------------------------------------------------------------------------------
Mission::Mission(Config config) : config_(std::move(config)) {}

void Mission::start_teach(std::string name, CameraSize camera) {
  if (state_ == MissionState::teaching || state_ == MissionState::relocalizing || state_ == MissionState::repeating)
    throw std::logic_error("cannot teach: the mission is " + std::string(to_string(state_)));
  repeater_.reset();
  recorder_ = std::make_unique<TeachRecorder>(std::move(name), camera, config_);
  state_ = MissionState::teaching;
  reason_.clear();
}

Route Mission::finish_teach() {
  if (state_ != MissionState::teaching || !recorder_) throw std::logic_error("not teaching");
  Route route = recorder_->take_route();
  recorder_.reset();
  state_ = MissionState::idle;
  reason_ = "teaching finished";
  return route;
}

Route Mission::abort_teach(std::string reason) {
  Route route = finish_teach();
  state_ = MissionState::aborted;
  reason_ = std::move(reason);
  return route;
}

void Mission::start_repeat(std::shared_ptr<const Route> route) { start_repeat(std::move(route), config_); }

void Mission::start_repeat(std::shared_ptr<const Route> route, const Config& config) {
  if (state_ == MissionState::teaching || state_ == MissionState::relocalizing || state_ == MissionState::repeating)
    throw std::logic_error("cannot repeat: the mission is " + std::string(to_string(state_)));
  repeater_ = std::make_unique<Repeater>(std::move(route), config);
  recorder_.reset();
  state_ = MissionState::relocalizing;
  reason_.clear();
}

void Mission::stop(std::string reason) {
  if (state_ == MissionState::idle || state_ == MissionState::finished || state_ == MissionState::aborted) return;
  recorder_.reset();
  state_ = MissionState::aborted;
  reason_ = std::move(reason);
}

Mission::Step Mission::observe(double t_s, const std::vector<Detection>& detections, const VehicleState& vehicle) {
  Step step;
  if (state_ == MissionState::teaching && recorder_) {
    step.keyframe = recorder_->observe(t_s, detections, vehicle);
  } else if ((state_ == MissionState::relocalizing || state_ == MissionState::repeating) && repeater_) {
    RepeatStep r = repeater_->observe(t_s, detections, vehicle);
    state_ = r.state;
    if (state_ == MissionState::finished) reason_ = "route finished";
    if (state_ == MissionState::aborted) reason_ = r.event;
    step.command = r.command;
    step.repeat = std::move(r);
  }
  step.state = state_;
  return step;
}

}  // namespace semvtr
