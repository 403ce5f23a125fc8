#include "semvtr/core/config.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace semvtr {
namespace {

using nlohmann::json;

// Each section lists its fields once; saving and loading both walk this list.
template <class Fn> void visit(FilterConfig& c, Fn&& f) {
  f("min_confidence", c.min_confidence);
  f("ignore_classes", c.ignore_classes);
}
template <class Fn> void visit(FlickerConfig& c, Fn&& f) {
  f("frames", c.frames);
  f("min_seen", c.min_seen);
  f("grow", c.grow);
  f("min_overlap", c.min_overlap);
}
template <class Fn> void visit(LabelVoteConfig& c, Fn&& f) {
  f("frames", c.frames);
  f("grow", c.grow);
  f("min_overlap", c.min_overlap);
  f("max_missed", c.max_missed);
}
template <class Fn> void visit(SimilarityConfig& c, Fn&& f) {
  f("alpha", c.alpha);
  f("scene_score", c.scene_score);
}
template <class Fn> void visit(MatcherConfig& c, Fn&& f) {
  f("window", c.window);
  f("velocity_min", c.velocity_min);
  f("velocity_max", c.velocity_max);
  f("velocity_step", c.velocity_step);
  f("min_score", c.min_score);
  f("min_margin", c.min_margin);
  f("exclusion_radius", c.exclusion_radius);
  f("plateau_radius", c.plateau_radius);
  f("plateau_fraction", c.plateau_fraction);
  f("plateau_gap", c.plateau_gap);
  f("relocalize_min_objects", c.relocalize_min_objects);
  f("cell_floor", c.cell_floor);
  f("prior_beta_ahead", c.prior_beta_ahead);
  f("prior_beta_behind", c.prior_beta_behind);
  f("prior_sigma", c.prior_sigma);
  f("prior_lead", c.prior_lead);
  f("prior_predict", c.prior_predict);
  f("prior_history", c.prior_history);
  f("prior_min_matches", c.prior_min_matches);
  f("local_search", c.local_search);
  f("local_radius", c.local_radius);
  f("local_collapse", c.local_collapse);
  f("max_heading_difference_deg", c.max_heading_difference_deg);
  f("relocalization_prior_sigma", c.relocalization_prior_sigma);
}
template <class Fn> void visit(ControllerConfig& c, Fn&& f) {
  f("gain", c.gain);
  f("compare_window", c.compare_window);
  f("compare_max_heading_difference_deg", c.compare_max_heading_difference_deg);
  f("lookahead_window", c.lookahead_window);
  f("funnel_weight", c.funnel_weight);
  f("yaw_deadband", c.yaw_deadband);
  f("forward_speed", c.forward_speed);
  f("max_yaw", c.max_yaw);
  f("search_yaw", c.search_yaw);
  f("decouple", c.decouple);
  f("pair_turned", c.pair_turned);
  f("heading_gain", c.heading_gain);
  f("heading_lead_keyframes", c.heading_lead_keyframes);
  f("lateral_control", c.lateral_control);
  f("lateral_gain", c.lateral_gain);
  f("max_lateral", c.max_lateral);
  f("lateral_border_px", c.lateral_offset.border_px);
  f("camera_hfov_deg", c.lateral_offset.camera_hfov_deg);
  f("camera_pitch_deg", c.lateral_offset.camera_pitch_deg);
  f("lateral_agreement_m", c.lateral_offset.agreement_m);
  f("lateral_min_agreeing", c.lateral_offset.min_agreeing);
  f("lateral_trust_lone_object", c.lateral_offset.trust_lone_object);
  f("lateral_reference_keyframes", c.lateral_reference_keyframes);
  f("lateral_reference_max_turn_deg", c.lateral_reference_max_turn_deg);
  f("altitude_hold", c.altitude_hold);
  f("altitude_hold_gain", c.altitude_hold_gain);
  f("altitude_control", c.altitude_control);
  f("altitude_gain", c.altitude_gain);
}
template <class Fn> void visit(MissionConfig& c, Fn&& f) {
  f("keyframe_interval_s", c.keyframe_interval_s);
  f("min_objects_per_keyframe", c.min_objects_per_keyframe);
  f("blind_gap_keyframes", c.blind_gap_keyframes);
  f("blind_min_s", c.blind_min_s);
  f("end_keyframes", c.end_keyframes);
  f("end_confirm_frames", c.end_confirm_frames);
  f("end_approach_keyframes", c.end_approach_keyframes);
  f("end_min_scale", c.end_min_scale);
  f("end_scale_frames", c.end_scale_frames);
  f("end_scale_position_fraction", c.end_scale_position_fraction);
  f("end_hold", c.end_hold);
  f("end_hold_keyframes", c.end_hold_keyframes);
  f("end_max_lateral_m", c.end_max_lateral_m);
  f("max_heading_difference_deg", c.max_heading_difference_deg);
  f("lost_timeout_s", c.lost_timeout_s);
  f("bridge_factor", c.bridge_factor);
  f("bridge_max_s", c.bridge_max_s);
  f("bridge_keyframes", c.bridge_keyframes);
  f("bridge_track_s", c.bridge_track_s);
  f("search_timeout_s", c.search_timeout_s);
  f("recover_s", c.recover_s);
  f("recover_lead_keyframes", c.recover_lead_keyframes);
  f("recover_yaw_gain", c.recover_yaw_gain);
  f("recover_at_start", c.recover_at_start);
  f("start_settle_deg", c.start_settle_deg);
  f("search_hold_gain", c.search_hold_gain);
  f("search_hold_position_gain", c.search_hold_position_gain);
}
template <class Fn> void visit_sections(Config& c, Fn&& f) {
  f("filter", c.filter);
  f("flicker", c.flicker);
  f("labels", c.labels);
  f("similarity", c.similarity);
  f("matcher", c.matcher);
  f("controller", c.controller);
  f("mission", c.mission);
}

json value_to_json(const SceneScore& s) {
  return s == SceneScore::one_to_one ? "one_to_one" : "best_match";
}
template <class T> json value_to_json(const T& v) { return v; }

[[noreturn]] void bad(const std::string& path, const std::string& what) {
  throw std::invalid_argument("configuration key '" + path + "': " + what);
}

void read_value(const json& j, const std::string& path, SceneScore& out) {
  if (j == "one_to_one") out = SceneScore::one_to_one;
  else if (j == "best_match") out = SceneScore::best_match;
  else bad(path, "expected \"one_to_one\" or \"best_match\", got " + j.dump());
}
void read_value(const json& j, const std::string& path, bool& out) {
  if (!j.is_boolean()) bad(path, "expected true or false, got " + j.dump());
  out = j.get<bool>();
}
void read_value(const json& j, const std::string& path, int& out) {
  if (!j.is_number_integer()) bad(path, "expected an integer, got " + j.dump());
  // Checked before narrowing: 4294967306 must not pass as 10.
  if (j.is_number_unsigned() ? j.get<std::uint64_t>() > std::uint64_t(std::numeric_limits<int>::max())
                             : j.get<std::int64_t>() < std::numeric_limits<int>::min() ||
                                   j.get<std::int64_t>() > std::numeric_limits<int>::max())
    bad(path, "expected an integer within " + std::to_string(std::numeric_limits<int>::min()) + ".." +
                  std::to_string(std::numeric_limits<int>::max()) + ", got " + j.dump());
  out = j.get<int>();
}
template <class T>
  requires std::is_floating_point_v<T>
void read_value(const json& j, const std::string& path, T& out) {
  if (!j.is_number()) bad(path, "expected a number, got " + j.dump());
  // A double beyond a float's range has no float value (converting it is undefined).
  if (std::abs(j.get<double>()) > double(std::numeric_limits<T>::max()))
    bad(path, "expected a number of magnitude at most " + std::to_string(std::numeric_limits<T>::max()) + ", got " + j.dump());
  out = j.get<T>();
}
void read_value(const json& j, const std::string& path, std::vector<std::string>& out) {
  if (!j.is_array()) bad(path, "expected an array of strings, got " + j.dump());
  std::vector<std::string> v;
  for (const auto& e : j) {
    if (!e.is_string()) bad(path, "expected an array of strings, got " + j.dump());
    v.push_back(e.get<std::string>());
  }
  out = std::move(v);
}

template <class Section>
void read_section(const json& j, const std::string& name, Section& section) {
  if (!j.is_object()) bad(name, "expected an object, got " + j.dump());
  std::set<std::string> known;
  visit(section, [&](const char* key, auto& field) {
    known.insert(key);
    if (auto it = j.find(key); it != j.end()) read_value(*it, name + "." + key, field);
  });
  for (const auto& [key, _] : j.items())
    if (!known.count(key)) bad(name + "." + key, "unknown key");
}

// Bounds on what a value sizes or indexes: the line search allocates velocities x (lines' row
// span), and keyframe counts are added to keyframe indices (int). Far above any useful value.
constexpr int kMaxVelocities = 1000;
constexpr double kMaxVelocity = 100;       // keyframes per observation, either way
constexpr double kMaxLineSpan = 2000;      // keyframes a line crosses over the window
constexpr int kMaxKeyframes = 1000000;     // keyframe counts and radii
constexpr int kMaxObservations = 100000;   // observation and frame counts
constexpr int kMaxReferenceKeyframes = 100;  // scenes merged per keyframe at the repeat's start

void need(bool ok, const std::string& path, const std::string& what) {
  if (!ok) bad(path, what);
}

void check_sizes(const Config& c) {
  const auto& m = c.matcher;
  const auto velocity = std::to_string(int(kMaxVelocity));
  need(std::abs(m.velocity_min) <= kMaxVelocity, "matcher.velocity_min", "must be within -" + velocity + ".." + velocity);
  need(std::abs(m.velocity_max) <= kMaxVelocity, "matcher.velocity_max", "must be within -" + velocity + ".." + velocity);
  need((m.velocity_max - m.velocity_min) / m.velocity_step + 1 <= kMaxVelocities, "matcher.velocity_step",
       "(velocity_max - velocity_min) / velocity_step + 1 velocities are searched: at most " +
           std::to_string(kMaxVelocities));
  need((m.velocity_max - m.velocity_min) * m.window <= kMaxLineSpan, "matcher.window",
       "(velocity_max - velocity_min) * window must be at most " + std::to_string(int(kMaxLineSpan)) + " keyframes");
  struct Bound {
    int value, lo, hi;
    const char* path;
  };
  const auto& mission = c.mission;
  const auto& controller = c.controller;
  // Lower bounds as check_ranges gives them; keys that may be negative are bounded both ways.
  for (const Bound& b : std::initializer_list<Bound>{
           {m.exclusion_radius, 0, kMaxKeyframes, "matcher.exclusion_radius"},
           {m.plateau_radius, 0, kMaxKeyframes, "matcher.plateau_radius"},
           {m.plateau_gap, 0, kMaxKeyframes, "matcher.plateau_gap"},
           {m.local_radius, 1, kMaxKeyframes, "matcher.local_radius"},
           {m.prior_history, 1, kMaxObservations, "matcher.prior_history"},
           {m.prior_min_matches, -kMaxObservations, kMaxObservations, "matcher.prior_min_matches"},
           {controller.compare_window, 1, kMaxKeyframes, "controller.compare_window"},
           {controller.lookahead_window, 1, kMaxKeyframes, "controller.lookahead_window"},
           {controller.heading_lead_keyframes, -kMaxKeyframes, kMaxKeyframes, "controller.heading_lead_keyframes"},
           {controller.lateral_reference_keyframes, 0, kMaxReferenceKeyframes, "controller.lateral_reference_keyframes"},
           {mission.blind_gap_keyframes, 1, kMaxKeyframes, "mission.blind_gap_keyframes"},
           {mission.end_keyframes, 1, kMaxKeyframes, "mission.end_keyframes"},
           // The paper's "from anywhere" is 2^30: subtracted from an index, never added.
           {mission.end_approach_keyframes, -(1 << 30), 1 << 30, "mission.end_approach_keyframes"},
           {mission.end_hold_keyframes, -kMaxKeyframes, kMaxKeyframes, "mission.end_hold_keyframes"},
           {mission.recover_lead_keyframes, -kMaxKeyframes, kMaxKeyframes, "mission.recover_lead_keyframes"},
           {mission.bridge_keyframes, 0, kMaxKeyframes, "mission.bridge_keyframes"},
           {mission.end_confirm_frames, 1, kMaxObservations, "mission.end_confirm_frames"},
           {mission.end_scale_frames, -kMaxObservations, kMaxObservations, "mission.end_scale_frames"}})
    need(b.value >= b.lo && b.value <= b.hi, b.path,
         "must be within " + std::to_string(b.lo) + ".." + std::to_string(b.hi));
}

void check_ranges(const Config& c) {
  need(c.filter.min_confidence >= 0 && c.filter.min_confidence <= 1, "filter.min_confidence",
       "must be within 0..1");
  need(c.flicker.frames >= 0 && c.flicker.frames <= 31, "flicker.frames", "must be 0..31");
  need(c.flicker.min_seen >= 1 && (c.flicker.frames <= 1 || c.flicker.min_seen <= c.flicker.frames), "flicker.min_seen",
       "must be 1..frames");
  need(c.flicker.grow > 0, "flicker.grow", "must be > 0");
  need(c.labels.frames >= 0 && c.labels.frames <= 1000, "labels.frames", "must be 0..1000");
  need(c.labels.grow > 0, "labels.grow", "must be > 0");
  need(c.labels.min_overlap > 0 && c.labels.min_overlap <= 1, "labels.min_overlap", "must be within (0, 1]");
  need(c.labels.max_missed >= 0 && c.labels.max_missed <= 1000, "labels.max_missed", "must be 0..1000");
  need(c.similarity.alpha > 0, "similarity.alpha", "must be > 0");
  need(c.mission.end_scale_position_fraction >= 0 && c.mission.end_scale_position_fraction <= 1,
       "mission.end_scale_position_fraction", "must be within 0..1");
  need(c.matcher.window >= 1 && c.matcher.window <= 200, "matcher.window", "must be 1..200");
  need(c.matcher.cell_floor >= 0 && c.matcher.cell_floor < 1, "matcher.cell_floor", "must be within 0..1");
  need(c.matcher.velocity_step > 0, "matcher.velocity_step", "must be > 0");
  need(c.matcher.velocity_max >= c.matcher.velocity_min, "matcher.velocity_max",
       "must be >= velocity_min");
  need(c.matcher.prior_sigma > 0, "matcher.prior_sigma", "must be > 0");
  need(c.matcher.prior_history >= 1, "matcher.prior_history", "must be >= 1");
  need(c.matcher.local_radius >= 1, "matcher.local_radius", "must be >= 1");
  need(c.matcher.exclusion_radius >= 0, "matcher.exclusion_radius", "must be >= 0");
  need(c.matcher.plateau_radius >= 0, "matcher.plateau_radius", "must be >= 0");
  need(c.matcher.plateau_fraction > 0 && c.matcher.plateau_fraction <= 1, "matcher.plateau_fraction",
       "must be within (0, 1]");
  need(c.matcher.plateau_gap >= 0, "matcher.plateau_gap", "must be >= 0");
  need(c.matcher.relocalize_min_objects >= 0, "matcher.relocalize_min_objects", "must be >= 0");
  need(c.controller.compare_window >= 1, "controller.compare_window", "must be >= 1");
  need(c.controller.lateral_reference_keyframes >= 0, "controller.lateral_reference_keyframes", "must be >= 0");
  need(c.controller.lookahead_window >= 1, "controller.lookahead_window", "must be >= 1");
  need(c.controller.funnel_weight >= 0 && c.controller.funnel_weight <= 1,
       "controller.funnel_weight", "must be within 0..1");
  need(c.controller.forward_speed >= 0 && c.controller.forward_speed <= 1,
       "controller.forward_speed", "must be within 0..1");
  need(c.mission.keyframe_interval_s > 0, "mission.keyframe_interval_s", "must be > 0");
  need(c.mission.blind_gap_keyframes >= 1, "mission.blind_gap_keyframes", "must be >= 1");
  need(c.mission.blind_min_s >= 0, "mission.blind_min_s", "must be >= 0");
  need(c.mission.end_keyframes >= 1, "mission.end_keyframes", "must be >= 1");
  need(c.mission.end_max_lateral_m >= 0, "mission.end_max_lateral_m", "must be >= 0 (0: off)");
  need(c.mission.end_confirm_frames >= 1, "mission.end_confirm_frames", "must be >= 1");
  need(c.mission.bridge_factor >= 0, "mission.bridge_factor", "must be >= 0 (0: off)");
  need(c.mission.bridge_max_s >= 0, "mission.bridge_max_s", "must be >= 0");
  need(c.mission.bridge_track_s >= 0, "mission.bridge_track_s", "must be >= 0");
  check_sizes(c);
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
  c.matcher.plateau_radius = 0;
  c.matcher.relocalize_min_objects = 0;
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
  c.controller.pair_turned = false;
  c.controller.compare_max_heading_difference_deg = 0.0;
  c.controller.altitude_hold = false;
  c.mission.end_keyframes = 1;
  c.mission.end_confirm_frames = 1;  // the authors stopped on the first match of the last keyframe
  c.mission.end_approach_keyframes = 1 << 30;
  c.mission.end_min_scale = 0.0;
  c.mission.end_scale_position_fraction = 0.0;
  c.mission.end_max_lateral_m = 0.0;
  c.mission.max_heading_difference_deg = 0.0;
  c.mission.recover_s = 0.0;
  return c;
}

}  // namespace

Config Config::named(std::string_view profile) {
  if (profile == "default") return Config{};
  if (profile == "paper") return paper_profile();
  throw std::invalid_argument("unknown configuration profile '" + std::string(profile) +
                              "' (known: default, paper)");
}

json to_json(const Config& config) {
  Config c = config;
  json out = json::object();
  out["profile"] = c.profile;
  visit_sections(c, [&](const char* name, auto& section) {
    json s = json::object();
    visit(section, [&](const char* key, auto& field) { s[key] = value_to_json(field); });
    out[name] = std::move(s);
  });
  return out;
}

Config apply_config_patch(const Config& base, const json& patch) {
  if (!patch.is_object()) bad("", "the configuration must be a JSON object, got " + patch.dump());
  Config c = base;
  std::set<std::string> known = {"profile"};
  visit_sections(c, [&](const char* name, auto& section) {
    known.insert(name);
    if (auto it = patch.find(name); it != patch.end()) read_section(*it, name, section);
  });
  for (const auto& [key, _] : patch.items())
    if (!known.count(key)) bad(key, "unknown key");
  check_ranges(c);
  return c;
}

Config config_from_json(const json& j) {
  if (!j.is_object()) bad("", "the configuration must be a JSON object, got " + j.dump());
  std::string profile = "default";
  if (auto it = j.find("profile"); it != j.end()) {
    if (!it->is_string()) bad("profile", "expected a string, got " + it->dump());
    profile = it->get<std::string>();
  }
  return apply_config_patch(Config::named(profile), j);
}

}  // namespace semvtr
