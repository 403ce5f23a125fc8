#pragma once
// Every tunable constant of semvtr, with its default, its unit and why it is there.
// Loaded from and saved to JSON; two named profiles: "paper" (the authors' values) and
// "default" (ours, tuned by experiment).

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "semvtr/core/lateral_offset.hpp"

namespace semvtr {

// Which detections a scene descriptor keeps.
struct FilterConfig {
  float min_confidence = 0.55f;  // detector confidence, 0..1 (paper: 0.55)
  // Classes that move by themselves and so make poor landmarks.
  std::vector<std::string> ignore_classes = {"person", "cat", "dog", "bird", "horse", "sheep",
                                             "cow", "elephant", "bear", "zebra", "giraffe"};
};

// Ours: which objects of the last few frames the funnel lane reads (flicker_filter.hpp). The
// matcher reads each frame as it came: over its window of observations that did better (office
// loop 110 against 132 of 150 at seeds 1, 4, 7 with both filtered).
struct FlickerConfig {
  int frames = 4;           // frames looked back over, this one included (<= 1: off, the paper)
  int min_seen = 2;         // ... in how many of them an object must have been seen
  float grow = 2.0f;        // boxes grown about their centres before they are compared
  float min_overlap = 0.2f; // grown boxes overlapping at least this (IoU) are the same object
};

// Ours: a real network calls one object by several names from frame to frame (a button "kite",
// then "surfboard"; a jug "vase", then "kite"). Each object tracked over the frames keeps the
// name with the most confidence behind it (label_vote.hpp), in the teach and in the repeat alike.
struct LabelVoteConfig {
  int frames = 0;           // a vote's weight halves over this many frames (0: off, names pass)
  float grow = 2.0f;        // boxes grown about their centres before they are compared
  float min_overlap = 0.3f; // grown boxes overlapping at least this (IoU) are the same object
  int max_missed = 3;       // frames an object may go unseen before its votes are forgotten
};

enum class SceneScore {
  one_to_one,  // sum over a one-to-one same-class matching / larger object count (method.md)
  best_match,  // authors' code: each current object's best same-class score / current count
};

struct SimilarityConfig {
  // Boxes are scaled by alpha about their centres before the Dice overlap (paper: 4; ours: 3,
  // sharper along the route, measured in docs/experiments.md).
  float alpha = 3.0f;
  SceneScore scene_score = SceneScore::one_to_one;
};

// SeqSLAM-like sequence matching with a temporality prior.
struct MatcherConfig {
  int window = 10;                 // observations kept (paper text: 10, authors' code: 5)
  double velocity_min = 0.5;       // keyframes per observation, slowest line searched
  double velocity_max = 2.0;       // keyframes per observation, fastest line searched
  double velocity_step = 0.125;    // keyframes per observation
  double min_score = 0.2;          // best line score (0..1) needed to be localized
  double min_margin = 1.15;        // best / best outside the exclusion radius needed to be localized
  int exclusion_radius = 15;       // keyframes around the best end index ignored for the margin
  // Ours: ... widened to the run of ends next to the best that score at least plateau_fraction of
  // it (gaps of plateau_gap ends allowed), up to plateau_radius keyframes either side. A drone
  // that stands still sees the same along a straight stretch, and that is one place: it localizes
  // there, and the pass the prior favours wins over a second pass by the same place. Six seeds:
  // office-loop starts on its doubled side had stood still unlocalized, then taken the second pass
  // (9 of 300 trials; 0 with start_settle_deg), and 0.6 / 8 against 1 / min_margin and 3 took the
  // loop from 292 to 295. 0 radius: the exclusion radius alone (the paper).
  int plateau_radius = 60;
  double plateau_fraction = 0.6;
  int plateau_gap = 8;
  // Ours: not localized for a whole window (or never yet), a fix needs at least this many objects
  // in the newest view: one object alone matched look-alikes elsewhere on the route (the office
  // loop flown counter-clockwise, seeds 1 and 4: 80 -> 84 of 100, earlier passes 3 -> 1; the four
  // worlds over six seeds 594/259/291/295 -> 593/260/293/296). 0: any view (the paper).
  int relocalize_min_objects = 2;
  // Scores below this carry no evidence (a tenth of the objects lining up) and are not kept, so
  // score columns stay sparse on long routes. 0 keeps every non-zero score (the authors).
  double cell_floor = 0.1;
  // Temporality prior S_t = S_s * (1 + beta * g(i)) / (1 + beta), g a Gaussian bump of peak 1.
  double prior_beta_ahead = 1.0;   // gain ahead of the prior centre
  double prior_beta_behind = 1.0;  // gain behind it (authors: 2 ahead, 1 behind)
  double prior_sigma = 8.0;        // keyframes, the bump's standard deviation
  double prior_lead = 1.0;         // keyframes the bump is centred ahead of the mean match
  // Ours: centre the bump where the velocity estimate puts the next observation, not on the
  // (lagging) mean of the last matches.
  bool prior_predict = true;
  int prior_history = 5;           // matched indices averaged for the prior centre
  int prior_min_matches = 4;       // matches needed before the prior is applied
  // Once localized, search a window around the prior first.
  bool local_search = true;
  int local_radius = 40;           // keyframes either side of the prior centre
  double local_collapse = 0.5;     // fall back to global when local best < this * last best
  // Ours: with the vehicle's heading, a keyframe taught facing more than this many degrees away
  // from the camera scores 0 for that observation: views almost a field of view (80 deg) apart
  // share few objects, so a match between them is a look-alike elsewhere on the route. Narrower
  // gates stop the drone homing on objects seen from off the route (40 deg: 261 against 283 of
  // 300 in Experiment I). 0 disables it (the paper).
  double max_heading_difference_deg = 70.0;
  // Ours: without enough matches for the prior, a repeat still expects to be where it was last
  // localized (or at the route's start, where the operator puts the drone): the prior is then a
  // bump of this many keyframes there. Where the route passes a place twice, the pass that comes
  // next wins (office loop: trials ending on an earlier pass 37 -> 12 of 150). 0: no prior
  // until prior_min_matches (the paper).
  double relocalization_prior_sigma = 100.0;
};

// Funnel lane + virtual funnel lane heading controller (Chen & Birchfield 2009, extended).
// Image x is normalised: u / width - 0.5, so the centre is 0 and the edges are +-0.5.
// Commands are Bebop PCMD fractions (-1..1) of the vehicle's max speed / yaw rate.
struct ControllerConfig {
  // Yaw command per normalised image offset (paper: 12). The vehicle answers a command in about
  // 0.25 s, and at 12 the yaw overshot and swung (sign flips 0.11-0.18 per yawing tick); at 8
  // seeds 1, 4, 7 gave 288/127/143/137 against 290/115/141/132 and the spotlights' extra time
  // fell from +38-42 to +22-35 % (6: 277/130/137/132; 10: 290/117/141/130).
  double gain = 8.0;
  int compare_window = 30;         // keyframes from the matched one compared with the view (W_f)
  // Ours: with the vehicle's heading, keyframes of the compare window taught facing more than this
  // many degrees away from the camera (over half the field of view) are left out: past a corner
  // they show other objects of the same classes, and those pairs steer the wrong way. The drone
  // yawed to and fro at corners: Experiment I's mean time 58-64 -> 46-51 s, the spotlights' 72-87
  // -> 49-56 s at seeds 1, 4, 7 (20 and 30 deg did alike). 0: every keyframe (the paper).
  double compare_max_heading_difference_deg = 45.0;
  int lookahead_window = 70;       // keyframes of the virtual funnel lane (W_v)
  double funnel_weight = 0.55;     // a in theta = a * funnel + (1 - a) * virtual
  double yaw_deadband = 0.05;      // |theta| below this flies forward, above it yaws
  double forward_speed = 0.25;     // forward command while on course
  double max_yaw = 0.6;            // clamp of the yaw command
  double search_yaw = -0.15;       // yaw command while not localized (rotate on the spot)
  // Yaw or forward, never both (the paper's Bebop flew badly). Ours: both, forward slowed in
  // proportion to the heading error: decoupled, a view that flickers (spotlights, moved objects)
  // kept theta over the deadband, and the drone crept up to the end yawing to and fro (six seeds:
  // Experiment I 46-53 -> 40-42 s, the moved world +25 % -> +16 % at seed 4, successes alike).
  bool decouple = false;
  // Ours: with both headings, pair the view's objects with those of the keyframes ahead of the
  // match as the camera would see them turned to each keyframe's heading (theta still from the
  // boxes as seen): at a corner, paired where they sit in the image, look-alikes steered away
  // from the turn (warehouse aisles). false: as seen (the paper).
  bool pair_turned = true;
  // Ours: with both headings, steer also towards the heading taught a little ahead: at a corner
  // with one object in view the funnel alone homes on that object (office loop: 55 -> 81 of
  // 150 at seeds 1, 4, 7; 0.3 cost the spotlights 15). 0: off (the paper).
  double heading_gain = 0.15;      // theta per radian of heading error
  int heading_lead_keyframes = 10; // keyframes ahead of the match whose taught heading is used
  // Ours: strafe to cancel a sideways offset from the taught path, estimated from the matched
  // objects and the vehicle's heading (lateral_offset.hpp). Off in the paper.
  bool lateral_control = true;
  double lateral_gain = 1.0;       // lateral command per metre of estimated offset
  double max_lateral = 0.3;        // clamp of the lateral command
  LateralOffsetConfig lateral_offset;
  // Ours: the offset is measured against the matched keyframe completed by its neighbours up to
  // this many keyframes either side taught facing within lateral_reference_max_turn_deg of it
  // (merge_scenes): the detector missed one of the arena's two end chairs in its last keyframe,
  // and the one chair in view then paired with the wrong one. Along a straight stretch the
  // neighbours place objects in the same lateral frame. 0: the matched keyframe alone.
  int lateral_reference_keyframes = 3;
  double lateral_reference_max_turn_deg = 5.0;
  // Ours: with the vehicle's altitude, fly at the altitude the matched keyframe was taught at (the
  // views then look as taught). Off in the paper; takes precedence over altitude_control.
  bool altitude_hold = true;
  double altitude_hold_gain = 1.0; // vertical command per metre of altitude error
  bool altitude_control = false;   // vertical term from matched boxes' vertical offsets
  double altitude_gain = 1.0;      // vertical command per normalised image offset
};

// Mission logic: teaching, end of route, losing localization.
struct MissionConfig {
  double keyframe_interval_s = 0.18;  // teach: one keyframe this often (paper: 290 in ~52 s)
  int min_objects_per_keyframe = 1;   // teach: scenes with fewer objects are skipped
  // Teach: a stretch where keyframes came more than this many intervals apart, for at least
  // blind_min_s, is reported blind (the arena flown the other way round: 16 s of its last leg).
  int blind_gap_keyframes = 3;
  double blind_min_s = 3.0;
  int end_keyframes = 3;             // the route ends when one of the last N keyframes ...
  int end_confirm_frames = 5;         // ... is matched this many consecutive observations
  // The end zone counts only when reached from a match at most this many keyframes before it,
  // so a jump to a look-alike of the end does not finish the route.
  int end_approach_keyframes = 25;
  // Ours: the end counts only once the objects matched with the last keyframe look at least this
  // large relative to how they were taught (median_scale_ratio, which ignores cut-off sizes):
  // along the view axis the matcher is loose, object scale is not. 0 disables it (the paper).
  double end_min_scale = 0.95;
  int end_scale_frames = 3;           // ... in this many observations that measure it, in a row
  // ... from the pairs whose boxes sit as their size says, within this fraction of the image's
  // width (median_scale_ratio): a corridor's end clocks, cut by the image's sides, paired with
  // bigger clocks nearer the centre 0.7 m short. 0: every pair.
  double end_scale_position_fraction = 0.1;
  // Ours: once there, stop flying forward while the end is confirmed (it otherwise overshot).
  bool end_hold = true;
  // ... and already when matched this many keyframes short of the end, facing the end's way: a
  // drone that joins the route's last stretch from the side is matched late, and flew past it
  // (Experiment I, seeds 1, 4, 7: 15 -> 0 wrong ends with the compare window's heading limit).
  int end_hold_keyframes = 50;
  // Ours: the end counts only while the lateral offset from the matched keyframe (when the view
  // gives one) is at most this many metres: from beside the end, facing it obliquely, its
  // objects can look their taught size. 0 disables it (the paper).
  double end_max_lateral_m = 0.3;
  // Ours: with the vehicle's heading, an end match taught facing more than this many degrees away
  // from where the camera faces now is a look-alike, not the end. 0 disables it (the paper).
  // (Applied to every match it cost successes: at corners the match runs ahead of the turn.)
  double max_heading_difference_deg = 45.0;
  double lost_timeout_s = 1.0;        // repeating, not localized this long: stop and search
  // Ours: lost within bridge_keyframes of a blind stretch (blind_stretches: the teach itself saw
  // too little there), keep following the route, the last match's lane and the heading taught
  // ahead, for bridge_factor times as long as the teach took over it (at most bridge_max_s)
  // before searching: the view past it is what relocalizes, and the spot the teach saw nothing
  // from is the worst place to search from (photo-arena with SSD: the end's last 1.4 m). Off (0)
  // by default until the end is also found with the real detector: bridged, drones flew on past
  // an end they did not confirm (docs/experiments.md, "The real detector in the loop").
  double bridge_factor = 0.0;
  double bridge_max_s = 12.0;
  int bridge_keyframes = 6;           // keyframes before its start (or after, plus the matcher's run-on)
  // ... and only on a track localized this long without a break: just relocalized, the match may
  // be a look-alike, and flying on from it with nothing in view left the arena.
  double bridge_track_s = 3.0;
  double search_timeout_s = 60.0;     // relocalizing this long without success: abort to hover
  // Ours: lost on the way (and the headings known), first turn to face the way the route was
  // taught a little ahead of where it was lost, and look there, before searching all round ...
  double recover_s = 6.0;             // seconds of this after the grace time (0: off, the paper)
  int recover_lead_keyframes = 10;    // keyframes ahead of the last match whose heading is faced
  double recover_yaw_gain = 0.6;      // yaw command per radian of heading error (clamped to max_yaw)
  // ... and the same at the start of a repeat, facing the heading taught just after the route's
  // start: the operator puts the drone near it (office loop: trials ending on an earlier pass
  // 25 -> 9 of 150 at seeds 1, 4, 7; docs/experiments.md).
  bool recover_at_start = true;
  // ... and while that turn is larger than this (degrees), the views go unmatched: a drone
  // turning on the spot looks like one flying a corner of the route (the office loop's start is
  // its closing corner: 4 of 300 trials took it). 0: matched while it turns.
  double start_settle_deg = 20.0;
  // Ours: while searching, command against the vehicle's own velocity estimate (forward and
  // lateral command per m/s; commands are fractions of the vehicle's top speed). 0: off (the paper).
  double search_hold_gain = 1.0;
  // ... and against how far it has moved since the search began (m/s per metre): starts 2 cm
  // from the arena's divider touched it while the drift was only damped (Experiment I, six seeds:
  // collisions 16 -> 4 of 600 at 3; 1: 589 successes, 3: 593).
  double search_hold_position_gain = 3.0;
};

struct Config {
  std::string profile = "default";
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
