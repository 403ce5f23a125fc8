#include "semvtr/core/config.hpp"

#include <array>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

#include "semvtr/core/json_reader.hpp"

namespace semvtr {
namespace {

using nlohmann::json;

constexpr std::array<std::pair<SceneScore, const char*>, 2> kSceneScores = {{
    {SceneScore::one_to_one, "one_to_one"},
    {SceneScore::best_match, "best_match"},
}};

// Bounds on what a value sizes or indexes: the line search allocates velocities x (lines' row
// span), and keyframe counts are added to keyframe indices (int). Far above any useful value.
constexpr int kMaxVelocities = 1000;
constexpr double kMaxVelocity = 100;         // keyframes per observation, either way
constexpr double kMaxLineSpan = 2000;        // keyframes a line crosses over the window
constexpr int kMaxKeyframes = 1000000;       // keyframe counts and radii
constexpr int kMaxObservations = 100000;     // observation and frame counts
constexpr int kMaxReferenceKeyframes = 100;  // scenes merged per keyframe at the repeat's start
constexpr Range kVelocities = Range::within(-kMaxVelocity, kMaxVelocity);
constexpr Range kKeyframeCount = Range::within(-kMaxKeyframes, kMaxKeyframes);  // may be negative
constexpr Range kObservationCount = Range::within(-kMaxObservations, kMaxObservations);
// The paper's "from anywhere" is 2^30: subtracted from an index, never added.
constexpr Range kFromAnywhere = Range::within(-(1 << 30), 1 << 30);
constexpr Range kOffAtZero = Range::at_least(0).because("0: off");

// Keys that moved to a section of their own: a configuration saved before the move (a recorded
// flight's) reads as its new form.
struct MovedKey {
  const char *from_section, *from_key, *to_section, *to_key;
};
constexpr std::array<MovedKey, 2> kMovedKeys = {{
    {"controller", "camera_hfov_deg", "lens", "hfov_deg"},
    {"controller", "camera_pitch_deg", "lens", "pitch_deg"},
}};

// Each section lists its fields once, with the values a number may take; saving and loading
// both walk this list.
template <class Fn> void visit(CameraLens& c, Fn&& f) {
  f("hfov_deg", c.hfov_deg, Range{.min = 0, .max = 180, .min_open = true, .max_open = true});
  f("pitch_deg", c.pitch_deg, Range::within(-90, 90));
}
template <class Fn> void visit(FilterConfig& c, Fn&& f) {
  f("min_confidence", c.min_confidence, Range::within(0, 1));
  f("ignore_classes", c.ignore_classes);
}
template <class Fn> void visit(FlickerConfig& c, Fn&& f) {
  f("frames", c.frames, Range::within(0, 31));
  f("min_seen", c.min_seen, Range::at_least(1));
  f("grow", c.grow, Range::above(0));
  f("min_overlap", c.min_overlap);
}
template <class Fn> void visit(LabelVoteConfig& c, Fn&& f) {
  f("frames", c.frames, Range::within(0, 1000));
  f("grow", c.grow, Range::above(0));
  f("min_overlap", c.min_overlap, Range::above(0, 1));
  f("max_missed", c.max_missed, Range::within(0, 1000));
}
template <class Fn> void visit(SimilarityConfig& c, Fn&& f) {
  f("alpha", c.alpha, Range::above(0));
  f("scene_score", c.scene_score, kSceneScores);
}
template <class Fn> void visit(MatcherConfig& c, Fn&& f) {
  f("window", c.window, Range::within(1, 200));
  f("velocity_min", c.velocity_min, kVelocities);
  f("velocity_max", c.velocity_max, kVelocities);
  f("velocity_step", c.velocity_step, Range::above(0));
  f("min_score", c.min_score);
  f("min_margin", c.min_margin);
  f("exclusion_radius", c.exclusion_radius, Range::within(0, kMaxKeyframes));
  f("plateau_radius", c.plateau_radius, Range::within(0, kMaxKeyframes));
  f("plateau_fraction", c.plateau_fraction, Range::above(0, 1));
  f("plateau_gap", c.plateau_gap, Range::within(0, kMaxKeyframes));
  f("relocalize_min_objects", c.relocalize_min_objects, Range::at_least(0));
  f("cell_floor", c.cell_floor, Range::within_below(0, 1));
  f("prior_beta_ahead", c.prior_beta_ahead);
  f("prior_beta_behind", c.prior_beta_behind);
  f("prior_sigma", c.prior_sigma, Range::above(0));
  f("prior_lead", c.prior_lead);
  f("prior_predict", c.prior_predict);
  f("prior_history", c.prior_history, Range::within(1, kMaxObservations));
  f("prior_min_matches", c.prior_min_matches, kObservationCount);
  f("local_search", c.local_search);
  f("local_radius", c.local_radius, Range::within(1, kMaxKeyframes));
  f("local_collapse", c.local_collapse);
  f("experiences_followed", c.experiences_followed, Range::within(0, 32000).because("0: all everywhere"));
  f("experience_probe_radius", c.experience_probe_radius, Range::within(0, kMaxKeyframes));
  f("experience_probe_every", c.experience_probe_every, Range::within(1, kMaxObservations));
  f("experience_align_radius", c.experience_align_radius, Range::within(0, kMaxKeyframes));
  f("experience_align_shift", c.experience_align_shift);
  f("max_heading_difference_deg", c.max_heading_difference_deg);
  f("relocalization_prior_sigma", c.relocalization_prior_sigma);
  f("prior_odometry", c.prior_odometry);
  f("prior_odometry_gate_m", c.prior_odometry_gate_m, kOffAtZero);
  f("prior_turn_gate_deg", c.prior_turn_gate_deg, Range::within(0, 180).because("0: off"));
  f("score_turned_min_deg", c.score_turned_min_deg, Range::within(0, 180).because("0: off"));
  f("score_turned_bucket_deg", c.score_turned_bucket_deg, Range::above(0, 90));
  f("turn_translation_gate_deg", c.turn_translation_gate_deg, Range::within(0, 180).because("0: off"));
  f("turn_translation_slack_m", c.turn_translation_slack_m, Range::at_least(0));
  f("turn_translation_slack_fraction", c.turn_translation_slack_fraction, Range::at_least(0));
  f("turn_translation_straight_keyframes", c.turn_translation_straight_keyframes, Range::within(0, kMaxKeyframes));
  f("turn_translation_prior", c.turn_translation_prior);
}
template <class Fn> void visit(ControllerConfig& c, Fn&& f) {
  f("gain", c.gain);
  f("compare_window", c.compare_window, Range::within(1, kMaxKeyframes));
  f("compare_max_heading_difference_deg", c.compare_max_heading_difference_deg);
  f("compare_max_turn_from_match_deg", c.compare_max_turn_from_match_deg, kOffAtZero);
  f("lookahead_window", c.lookahead_window, Range::within(1, kMaxKeyframes));
  f("lookahead_straight_past_end", c.lookahead_straight_past_end);
  f("funnel_weight", c.funnel_weight, Range::within(0, 1));
  f("yaw_deadband", c.yaw_deadband);
  f("forward_speed", c.forward_speed, Range::within(0, 1));
  f("max_yaw", c.max_yaw);
  f("search_yaw", c.search_yaw);
  f("decouple", c.decouple);
  f("pair_turned", c.pair_turned);
  f("heading_gain", c.heading_gain);
  f("heading_lead_keyframes", c.heading_lead_keyframes, kKeyframeCount);
  f("lateral_control", c.lateral_control);
  f("lateral_gain", c.lateral_gain);
  f("max_lateral", c.max_lateral);
  f("lateral_border_px", c.lateral_offset.border_px);
  f("lateral_agreement_m", c.lateral_offset.agreement_m);
  f("lateral_min_agreeing", c.lateral_offset.min_agreeing);
  f("lateral_trust_lone_object", c.lateral_offset.trust_lone_object);
  f("lateral_floor_placement", c.lateral_offset.floor_placement);
  f("lateral_reference_keyframes", c.lateral_reference_keyframes, Range::within(0, kMaxReferenceKeyframes));
  f("lateral_reference_max_turn_deg", c.lateral_reference_max_turn_deg);
  f("lateral_lone_away_from_look_alikes", c.lateral_lone_away_from_look_alikes);
  f("lateral_look_alike_reach_m", c.lateral_look_alikes.reach_m, Range::at_least(0));
  f("lateral_look_alike_reach_keyframes", c.lateral_look_alikes.reach_keyframes, Range::within(0, kMaxKeyframes));
  f("lateral_from_experience", c.lateral_from_experience);
  f("altitude_hold", c.altitude_hold);
  f("altitude_hold_gain", c.altitude_hold_gain);
  f("altitude_control", c.altitude_control);
  f("altitude_gain", c.altitude_gain);
}
template <class Fn> void visit(MissionConfig& c, Fn&& f) {
  f("keyframe_interval_s", c.keyframe_interval_s, Range::above(0));
  f("min_objects_per_keyframe", c.min_objects_per_keyframe);
  f("blind_gap_keyframes", c.blind_gap_keyframes, Range::within(1, kMaxKeyframes));
  f("blind_min_s", c.blind_min_s, Range::at_least(0));
  f("end_keyframes", c.end_keyframes, Range::within(1, kMaxKeyframes));
  f("end_confirm_frames", c.end_confirm_frames, Range::within(1, kMaxObservations));
  f("end_approach_keyframes", c.end_approach_keyframes, kFromAnywhere);
  f("end_min_scale", c.end_min_scale);
  f("end_scale_frames", c.end_scale_frames, kObservationCount);
  f("end_scale_window", c.end_scale_window, Range::within(1, 32));
  f("end_look_alike_extra_frames", c.end_look_alike_extra_frames, Range::within(0, 16));
  f("end_scale_position_fraction", c.end_scale_position_fraction, Range::within(0, 1));
  f("end_reference_keyframes", c.end_reference_keyframes, Range::within(1, kMaxKeyframes));
  f("end_hold", c.end_hold);
  f("end_hold_keyframes", c.end_hold_keyframes, kKeyframeCount);
  f("end_max_lateral_m", c.end_max_lateral_m, kOffAtZero);
  f("end_lateral_at_look_alikes", c.end_lateral_at_look_alikes);
  f("max_heading_difference_deg", c.max_heading_difference_deg);
  f("lost_timeout_s", c.lost_timeout_s);
  f("bridge_factor", c.bridge_factor, kOffAtZero);
  f("bridge_max_s", c.bridge_max_s, Range::at_least(0));
  f("bridge_keyframes", c.bridge_keyframes, Range::within(0, kMaxKeyframes));
  f("bridge_track_s", c.bridge_track_s, Range::at_least(0));
  f("search_timeout_s", c.search_timeout_s);
  f("recover_s", c.recover_s);
  f("recover_lead_keyframes", c.recover_lead_keyframes, kKeyframeCount);
  f("recover_yaw_gain", c.recover_yaw_gain);
  f("recover_at_start", c.recover_at_start);
  f("start_settle_deg", c.start_settle_deg);
  f("search_hold_gain", c.search_hold_gain);
  f("search_hold_position_gain", c.search_hold_position_gain);
  f("odometer_turn_m_per_rad", c.odometer_turn_m_per_rad, Range::at_least(0));
  f("steer_max_lead_m", c.steer_max_lead_m, kOffAtZero);
  f("steer_turn_gate_deg", c.steer_turn_gate_deg, Range::within(0, 180).because("0: off"));
  f("compass_bias_max_deg", c.compass_bias.max_deg, Range::within(0, 45));
  f("compass_bias_min_weight_m2", c.compass_bias.min_weight_m2, Range::at_least(0));
  f("compass_bias_memory_m2", c.compass_bias.memory_weight_m2, Range::above(0));
  f("end_trend", c.end_trend.enabled);
  f("end_trend_min_points", c.end_trend.min_points, Range::within(2, 64));
  f("end_trend_max_points", c.end_trend.max_points, Range::within(2, 64));
  f("end_trend_min_ratio", c.end_trend.min_ratio, Range::above(0));
  f("end_trend_max_residual", c.end_trend.max_residual, Range::above(0));
  f("end_trend_min_span_m", c.end_trend.min_span_m, Range::at_least(0));
  f("end_trend_min_slope_per_m", c.end_trend.min_slope_per_m, Range::at_least(0));
  f("end_trend_max_ahead_m", c.end_trend.max_ahead_m, Range::at_least(0));
  f("end_blind_max_m", c.end_blind_max_m, kOffAtZero);
}
template <class Fn> void visit_sections(Config& c, Fn&& f) {
  f("lens", c.lens);
  f("filter", c.filter);
  f("flicker", c.flicker);
  f("labels", c.labels);
  f("similarity", c.similarity);
  f("matcher", c.matcher);
  f("controller", c.controller);
  f("mission", c.mission);
}

json value_to_json(const SceneScore& s) {
  for (const auto& [score, name] : kSceneScores)
    if (score == s) return name;
  return "?";
}
template <class T> json value_to_json(const T& v) { return v; }

// Checks across a section's fields, once its values are read; most sections have none.
void check(const JsonReader& r, const FlickerConfig& c) {
  r.check(c.frames <= 1 || c.min_seen <= c.frames, "min_seen",
          "must be at most frames (" + std::to_string(c.frames) + "), got " + std::to_string(c.min_seen));
}
void check(const JsonReader& r, const MatcherConfig& m) {
  r.check(m.velocity_max >= m.velocity_min, "velocity_max", "must be >= velocity_min");
  r.check((m.velocity_max - m.velocity_min) / m.velocity_step + 1 <= kMaxVelocities, "velocity_step",
          "(velocity_max - velocity_min) / velocity_step + 1 velocities are searched: at most " +
              std::to_string(kMaxVelocities));
  r.check((m.velocity_max - m.velocity_min) * m.window <= kMaxLineSpan, "window",
          "(velocity_max - velocity_min) * window must be at most " + std::to_string(int(kMaxLineSpan)) + " keyframes");
}
void check(const JsonReader& r, const MissionConfig& m) {
  r.check(m.end_scale_frames <= 32, "end_scale_frames", "must be at most 32 (observations remembered)");
  r.check(m.end_scale_frames + m.end_look_alike_extra_frames <= 32, "end_look_alike_extra_frames",
          "end_scale_frames + end_look_alike_extra_frames must be at most 32 (observations remembered)");
}
template <class Section> void check(const JsonReader&, const Section&) {}

// `patch` with each moved key at its new place; both places given is an error.
json with_moved_keys(json patch) {
  for (const auto& m : kMovedKeys) {
    if (!patch.contains(m.from_section) || !patch[m.from_section].is_object() ||
        !patch[m.from_section].contains(m.from_key))
      continue;
    const std::string to = std::string(m.to_section) + "." + m.to_key;
    if (patch.contains(m.to_section) && patch[m.to_section].is_object() && patch[m.to_section].contains(m.to_key))
      throw JsonError({}, std::string(m.from_section) + "." + m.from_key, "moved to " + to + ", which is given too");
    if (patch.contains(m.to_section) && !patch[m.to_section].is_object()) continue;  // the reader says what is wrong
    patch[m.to_section][m.to_key] = std::move(patch[m.from_section][m.from_key]);
    patch[m.from_section].erase(m.from_key);
  }
  return patch;
}

template <class Section> void read_section(const JsonReader& r, Section& section) {
  r.object();
  visit(section, [&](const char* key, auto& field, const auto&... how) { r.read(key, field, how...); });
  r.reject_unknown();
  check(r, section);
}

Config paper_profile() {
  Config c;
  c.profile = "paper";
  c.similarity.scene_score = SceneScore::best_match;
  c.similarity.alpha = 4.0f;
  c.matcher.window = 5;
  c.matcher.velocity_min = -2.0;
  c.matcher.velocity_max = 4.0;
  c.matcher.velocity_step = 0.25;
  c.matcher.min_score = 0.2;
  c.matcher.min_margin = 1.0;  // the authors only thresholded the best score
  c.matcher.cell_floor = 0.0;
  c.matcher.prior_beta_ahead = 2.0;
  c.matcher.prior_beta_behind = 1.0;
  c.matcher.prior_sigma = 4.47;  // variance 20 keyframes^2
  c.matcher.prior_lead = 1.0;
  c.matcher.prior_predict = false;
  c.matcher.local_search = false;
  c.matcher.max_heading_difference_deg = 0.0;
  c.matcher.relocalization_prior_sigma = 0.0;
  c.matcher.prior_odometry = false;
  c.matcher.plateau_radius = 0;
  c.matcher.relocalize_min_objects = 0;
  c.matcher.turn_translation_gate_deg = 0.0;
  c.controller.gain = 7.0;
  c.controller.funnel_weight = 0.55;
  c.controller.yaw_deadband = 0.05;
  c.controller.forward_speed = 0.07;
  c.controller.decouple = true;
  c.controller.search_yaw = -0.01;
  c.controller.lateral_control = false;
  c.controller.lateral_offset.trust_lone_object = false;
  c.controller.lateral_reference_keyframes = 0;
  c.mission.search_hold_gain = 0.0;
  c.flicker.frames = 1;
  c.mission.end_hold = false;
  c.controller.heading_gain = 0.0;
  c.controller.lookahead_straight_past_end = false;
  c.controller.pair_turned = false;
  c.controller.compare_max_heading_difference_deg = 0.0;
  c.controller.compare_max_turn_from_match_deg = 0.0;
  c.controller.altitude_hold = false;
  c.mission.end_keyframes = 1;
  c.mission.end_confirm_frames = 1;  // the authors stopped on the first match of the last keyframe
  c.mission.end_approach_keyframes = 1 << 30;
  c.mission.end_min_scale = 0.0;
  c.mission.end_scale_position_fraction = 0.0;
  c.mission.end_max_lateral_m = 0.0;
  c.mission.max_heading_difference_deg = 0.0;
  c.mission.recover_s = 0.0;
  c.mission.compass_bias.max_deg = 0.0;
  return c;
}

}  // namespace

Config Config::named(std::string_view profile) {
  if (profile == "default") return Config{};
  if (profile == "paper") return paper_profile();
  throw std::invalid_argument("unknown configuration profile '" + std::string(profile) + "' (known: default, paper)");
}

json to_json(const Config& config) {
  Config c = config;
  json out = json::object();
  out["profile"] = c.profile;
  visit_sections(c, [&](const char* name, auto& section) {
    json s = json::object();
    visit(section, [&](const char* key, auto& field, const auto&...) { s[key] = value_to_json(field); });
    out[name] = std::move(s);
  });
  return out;
}

Config apply_config_patch(const Config& base, const json& given) {
  JsonReader(given).object();
  const json patch = with_moved_keys(given);
  // The patch over all of the base's values, so that the result is checked as a whole.
  json merged = to_json(base);
  for (const auto& [name, value] : patch.items()) {
    if (name == "profile") continue;  // it chose the base (config_from_json), which keeps its name
    if (value.is_object() && merged.contains(name))
      for (const auto& [key, v] : value.items()) merged[name][key] = v;
    else
      merged[name] = value;
  }
  const JsonReader r(merged);
  Config c = base;
  r.has("profile");
  visit_sections(c, [&](const char* name, auto& section) { read_section(r.at(name), section); });
  r.reject_unknown();
  return c;
}

Config config_from_json(const json& j) {
  std::string profile = "default";
  JsonReader(j).object().read("profile", profile);
  return apply_config_patch(Config::named(profile), j);
}

}  // namespace semvtr
