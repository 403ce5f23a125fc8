#pragma once
// Every tunable constant of semvtr: its intent, its unit and the paper's value, one line each.
// Loaded from and saved to JSON; two named profiles: "paper" (the authors' values) and
// "default" (ours). "Ours" marks what the paper does not have; why each value is what it is, with
// the runs that chose it, is in docs/experiments.md ("Parameters and their evidence").

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "semvtr/core/camera_geometry.hpp"
#include "semvtr/core/compass_bias.hpp"
#include "semvtr/core/end_trend.hpp"
#include "semvtr/core/lateral_offset.hpp"
#include "semvtr/core/look_alikes.hpp"

namespace semvtr {

// Which detections a scene descriptor keeps.
struct FilterConfig {
  float min_confidence = 0.55f;  // detector confidence 0..1 below which a detection is dropped (paper: 0.55)
  // Classes that move by themselves and so make poor landmarks.
  std::vector<std::string> ignore_classes = {"person", "cat",      "dog",  "bird",  "horse",  "sheep",
                                             "cow",    "elephant", "bear", "zebra", "giraffe"};
};

// Ours: the objects of the last few frames the funnel lane reads (flicker_filter.hpp); the matcher
// reads each frame as it came.
struct FlickerConfig {
  int frames = 4;            // frames looked back over, this one included (<= 1: off, the paper)
  int min_seen = 2;          // frames of those an object must be seen in
  float grow = 2.0f;         // factor boxes are grown by about their centres before comparing
  float min_overlap = 0.2f;  // IoU of grown boxes above which they are the same object
};

// Ours: one name per tracked object, the one with the most confidence behind it (label_vote.hpp),
// in the teach and the repeat alike: a real network calls one object by several names.
struct LabelVoteConfig {
  int frames = 0;            // frames over which a vote's weight halves (0: off, names pass as seen)
  float grow = 2.0f;         // factor boxes are grown by about their centres before comparing
  float min_overlap = 0.3f;  // IoU of grown boxes above which they are the same object
  int max_missed = 3;        // frames an object may go unseen before its votes are forgotten
};

enum class SceneScore {
  one_to_one,  // sum over a one-to-one same-class matching / larger object count (method.md)
  best_match,  // authors' code: each current object's best same-class score / current count
};

struct SimilarityConfig {
  float alpha = 3.0f;  // factor boxes are scaled by about their centres before the Dice overlap (paper: 4)
  SceneScore scene_score = SceneScore::one_to_one;
};

// SeqSLAM-like sequence matching with a temporality prior.
struct MatcherConfig {
  int window = 10;               // observations kept (paper text: 10, authors' code: 5)
  double velocity_min = 0.5;     // keyframes per observation, slowest line searched
  double velocity_max = 2.0;     // keyframes per observation, fastest line searched
  double velocity_step = 0.125;  // keyframes per observation between lines searched
  double min_score = 0.2;        // best line score (0..1) needed to be localized
  double min_margin = 1.15;      // best / best outside the exclusion radius needed to be localized
  int exclusion_radius = 15;     // keyframes around the best end index ignored for the margin
  // Ours: the exclusion widened to the run of ends beside the best scoring at least
  // plateau_fraction of it (gaps of plateau_gap allowed), up to plateau_radius either side:
  // a straight stretch seen standing still is one place. 0 radius: the exclusion radius alone.
  int plateau_radius = 60;        // keyframes either side
  double plateau_fraction = 0.6;  // of the best score
  int plateau_gap = 8;            // keyframes
  // ours: objects the newest view needs for a fix while not localized (0: any)
  int relocalize_min_objects = 2;
  // scores below this are evidence of nothing and not kept (0: keep all, the authors)
  double cell_floor = 0.1;
  // Temporality prior S_t = S_s * (1 + beta * g(i)) / (1 + beta), g a Gaussian bump of peak 1.
  double prior_beta_ahead = 1.0;   // gain ahead of the prior centre (authors: 2)
  double prior_beta_behind = 1.0;  // gain behind it (authors: 1)
  double prior_sigma = 8.0;        // keyframes, the bump's standard deviation
  double prior_lead = 1.0;         // keyframes the bump is centred ahead of the mean match
  bool prior_predict = true;       // ours: centre the bump where the velocity puts the next observation
  int prior_history = 5;           // matched indices averaged for the prior centre
  int prior_min_matches = 4;       // matches needed before the prior is applied
  bool local_search = true;        // once localized, search a window around the prior first
  int local_radius = 40;           // keyframes either side of the prior centre
  double local_collapse = 0.5;     // fall back to global when local best < this * last best
  // ours, routes with experiences: once localized, the experiences a new observation is scored
  // against over the whole local window, those that scored best near the recent matches; the
  // others only within experience_probe_radius keyframes of the prior centre (0: all everywhere)
  int experiences_followed = 1;
  int experience_probe_radius = 3;  // keyframes either side of the prior centre
  // ours: the probe only every this many localized observations (1: every one); the followed
  // ones are rated on the others
  int experience_probe_every = 4;
  // ours: a kept repeat's observations re-placed at the taught keyframe within this many of
  // their match that each scores best against (ExperienceRecorder::experience; 0: as matched),
  // and with experience_align_shift their boxes moved onto the shared objects' taught boxes
  int experience_align_radius = 10;
  bool experience_align_shift = false;
  // ours: keyframes taught facing farther from the camera score 0 (0: off)
  double max_heading_difference_deg = 70.0;
  // ours: keyframes, the prior about the last fix (or the start) before there is one (0: off)
  double relocalization_prior_sigma = 100.0;
  // ours: centre the bump where the vehicle's own path length since its matches puts it, on
  // routes taught with one (mission.odometer_turn_m_per_rad); else where the velocity puts it
  bool prior_odometry = true;
  // ours: with prior_odometry, a fix more than this many metres of taught path ahead of where the
  // path flown puts the drone does not move the prior, until `window` such fixes in a row (0: off)
  double prior_odometry_gate_m = 0.0;
  // ours: with prior_odometry, nor does a fix past where the taught path, from where the path
  // flown puts the drone, turns more than this (degrees): the views seen yawing at a corner's
  // start are those of the turn's keyframes, taught farther on (0: off)
  double prior_turn_gate_deg = 0.0;
  // ours: a keyframe taught facing more than this (degrees) from the camera, both headings known,
  // scores the view turned to its heading (turned_view, with Config::lens), not as seen: a view
  // yawed at a corner's start then scores the corner's start with its objects turned back, not
  // the turn's keyframe it happens to face as (0: off, every keyframe against the view as seen)
  double score_turned_min_deg = 0.0;
  // ... the turn rounded to a multiple of this (degrees), the view turned once per multiple
  double score_turned_bucket_deg = 2.0;
  // ours: a fix past where the taught path, from the last fix on a straight leg (the anchor),
  // turns more than this (degrees) counts only as far as the translation flown since the anchor
  // (the vehicle's own, turns not counted) covers the teach's translation to it (its odometer
  // less the turn credit), for the prior and the keyframe steered by: a drone yawing early at a
  // corner sees the turn's views wherever it is, but it has not flown there (0: off)
  double turn_translation_gate_deg = 10.0;
  double turn_translation_slack_m = 0.1;          // ... metres of translation allowed beyond it
  double turn_translation_slack_fraction = 0.15;  // ... and this share of the translation flown since the anchor
  // ... a straight leg's keyframe: the taught heading within half the gate of its own this many
  // keyframes either side
  int turn_translation_straight_keyframes = 3;
  bool turn_translation_prior = true;  // ... the prior counts the fix held so (false: the steered keyframe only)
};

// Funnel lane + virtual funnel lane heading controller (Chen & Birchfield 2009, extended).
// Image x is normalised: u / width - 0.5, so the centre is 0 and the edges are +-0.5.
// Commands are Bebop PCMD fractions (-1..1) of the vehicle's max speed / yaw rate.
struct ControllerConfig {
  double gain = 8.0;        // yaw command per normalised image offset (paper: 12)
  int compare_window = 30;  // keyframes from the matched one compared with the view (W_f)
  // ours: compare-window keyframes taught facing farther away are left out (0: off)
  double compare_max_heading_difference_deg = 45.0;
  // ours: ... and those taught facing farther than this from the matched keyframe, so that the
  // drone's own early yaw into a corner does not admit the corner's keyframes (0: off)
  double compare_max_turn_from_match_deg = 10.0;
  int lookahead_window = 70;  // keyframes of the virtual funnel lane (W_v)
  // ours: the lane's steps past the route's end count as straight (false: the mean of those left)
  bool lookahead_straight_past_end = true;
  double funnel_weight = 0.55;  // a in theta = a * funnel + (1 - a) * virtual
  double yaw_deadband = 0.05;   // |theta| below this flies forward, above it yaws
  double forward_speed = 0.25;  // forward command while on course
  double max_yaw = 0.6;         // clamp of the yaw command
  double search_yaw = -0.15;    // yaw command while not localized (rotate on the spot)
  // true: yaw or forward, never both (the paper); ours: forward slowed by the heading error
  bool decouple = false;
  // ours: pair the view with keyframes ahead as if turned to their headings (false: as seen)
  bool pair_turned = true;
  // ours: theta per radian of error to the heading taught ahead (0: off, the paper)
  double heading_gain = 0.15;
  int heading_lead_keyframes = 10;  // keyframes ahead of the match whose taught heading is used
  // ours: strafe to cancel the offset from the taught path (lateral_offset.hpp)
  bool lateral_control = true;
  double lateral_gain = 1.0;  // lateral command per metre of estimated offset
  double max_lateral = 0.3;   // clamp of the lateral command
  LateralOffsetConfig lateral_offset;
  // ours: neighbours either side completing the offset's reference (0: the match alone)
  int lateral_reference_keyframes = 3;
  double lateral_reference_max_turn_deg = 5.0;  // ... taught facing within this of the matched keyframe
  // ours: a lone object answers only where the route saw no two of its class near the matched
  // keyframe (look_alikes.hpp; false: wherever it is alone in both views)
  bool lateral_lone_away_from_look_alikes = true;
  LookAlikeConfig lateral_look_alikes;  // what "near" is
  // ours: where the taught keyframe gives no lateral estimate, the experience the matcher followed
  // gives it from its observation there (what the place looks like now: one chair left of two),
  // completed and screened for look-alikes by that experience's own keyframes (false: the teach
  // alone; routes without experiences are unaffected)
  bool lateral_from_experience = true;
  // ours: fly at the matched keyframe's taught altitude (precedes altitude_control)
  bool altitude_hold = true;
  double altitude_hold_gain = 1.0;  // vertical command per metre of altitude error
  bool altitude_control = false;    // vertical term from matched boxes' vertical offsets
  double altitude_gain = 1.0;       // vertical command per normalised image offset
};

// Mission logic: teaching, end of route, losing localization.
struct MissionConfig {
  double keyframe_interval_s = 0.18;  // teach: one keyframe this often (paper: 290 in ~52 s)
  int min_objects_per_keyframe = 1;   // teach: scenes with fewer objects are skipped
  int blind_gap_keyframes = 3;        // teach: keyframe intervals between two keyframes that make a gap ...
  double blind_min_s = 3.0;           // ... and seconds of such gaps reported as a blind stretch
  int end_keyframes = 3;              // the route ends when one of the last N keyframes ...
  int end_confirm_frames = 5;         // ... is matched this many consecutive observations
  // ... reached from a match at most this many keyframes before the end zone
  int end_approach_keyframes = 25;
  // ours: ... once the end's objects look at least this large against taught (0: off)
  double end_min_scale = 0.95;
  int end_scale_frames = 3;  // ... in this many measuring observations ...
  int end_scale_window = 5;  // ... of the last this many (end_scale_frames: in a row)
  // ours: where the end's objects have look-alikes near the end (look_alikes.hpp, with the
  // controller's lateral_look_alikes reach), this many more of a window this much longer (0: as
  // elsewhere; at most 32 observations in all)
  int end_look_alike_extra_frames = 0;
  // ... of pairs sitting as their size says, within this of the image width (0: all)
  double end_scale_position_fraction = 0.1;
  // ours: the end's size reference is each box's median over the last N keyframes (1: the last)
  int end_reference_keyframes = 5;
  bool end_hold = true;         // ours: no forward command while the end is confirmed
  int end_hold_keyframes = 50;  // ... from this many keyframes short of the end, facing its way
  // ours: metres beside the path beyond which the end does not count (0: off)
  double end_max_lateral_m = 0.3;
  // ours: ... and where the route saw look-alikes near its end (look_alikes.hpp, with the
  // controller's lateral_look_alikes reach) the end counts only with such an estimate
  bool end_lateral_at_look_alikes = false;
  // ours: an end match taught facing farther from the camera is a look-alike (0: off)
  double max_heading_difference_deg = 45.0;
  double lost_timeout_s = 1.0;  // repeating, not localized this long: stop and search
  // Ours: lost near a blind stretch, follow the last lane and the heading ahead for bridge_factor
  // times the teach's time over it (at most bridge_max_s) before searching. 0: off.
  double bridge_factor = 0.0;
  double bridge_max_s = 12.0;      // seconds
  int bridge_keyframes = 6;        // keyframes before its start (or after, plus the matcher's run-on)
  double bridge_track_s = 3.0;     // ... only on a track localized this long without a break
  double search_timeout_s = 60.0;  // relocalizing this long without success: abort to hover
  // ours: seconds of first facing the heading taught ahead of where it was lost (0: off)
  double recover_s = 6.0;
  int recover_lead_keyframes = 10;  // keyframes ahead of the last match whose heading is faced
  double recover_yaw_gain = 0.6;    // yaw command per radian of heading error (clamped to max_yaw)
  // ours: the same at the start, facing the heading just after the route's start
  bool recover_at_start = true;
  // ... views go unmatched while that turn is larger than this (0: matched)
  double start_settle_deg = 20.0;
  // ours: searching, command per m/s against the vehicle's own velocity (0: off)
  double search_hold_gain = 1.0;
  double search_hold_position_gain = 3.0;  // ... and m/s per metre moved since the search began
  double odometer_turn_m_per_rad = 0.5;    // ours: metres of path a radian of turn counts as (odometer.hpp)
  // ours: the keyframe steered by is the match held to at most this many metres of taught path
  // ahead of where the path flown puts the drone (SequenceMatcher::held_to_path; 0: the match)
  double steer_max_lead_m = 0.0;
  // ours: ... and held before the first keyframe past it at which the taught path has turned
  // more than this (degrees) from its heading there: the turn waits for the path flown (0: off)
  double steer_turn_gate_deg = 0.0;
  // ours: the compass's bias against the teach's, learnt from the lateral estimates and taken off
  // the vehicle's heading (compass_bias.hpp)
  CompassBiasConfig compass_bias;
  // ours: the end also where the trend of its objects' size over the path flown puts it
  // (end_trend.hpp), even once the views go blind near it
  EndTrendConfig end_trend;
  // ours: where no view reads the end's objects' size after a match on the path at most this many
  // metres of taught path short of the end (the end zone emptied since the teach), the drone flies
  // on from the match that puts the end nearest and the end is where the path flown (no turns
  // counted) has covered the taught path from it, after end_confirm_frames such views (0: off)
  double end_blind_max_m = 0.0;
};

// One section per component; the matcher and the controller know theirs by a nested name too
// (SequenceMatcher::Config is MatcherConfig, FunnelController::Config ControllerConfig).
struct Config {
  std::string profile = "default";
  // The camera's field of view and tilt (camera_geometry.hpp), for bearings, the pairing of a
  // turned view and the end's size; JSON "lens": {"hfov_deg", "pitch_deg"}.
  CameraLens lens;
  FilterConfig filter;
  FlickerConfig flicker;
  LabelVoteConfig labels;
  SimilarityConfig similarity;
  MatcherConfig matcher;
  ControllerConfig controller;
  MissionConfig mission;

  // A named profile: "default" or "paper". Throws std::invalid_argument for another name.
  static Config named(std::string_view profile);
};

// JSON: every section and key optional (missing keys keep the profile's value); an unknown key
// or a wrong type throws std::invalid_argument naming the key path, e.g. "matcher.window"; so
// does a value out of range, including those that would size the work beyond reason.
nlohmann::json to_json(const Config& config);
// Starts from the profile named by json["profile"] (default "default") and applies the rest.
Config config_from_json(const nlohmann::json& json);
// Applies `patch` on top of `base` with the same rules.
Config apply_config_patch(const Config& base, const nlohmann::json& patch);

}  // namespace semvtr
