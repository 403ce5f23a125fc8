#pragma once
// The mission state machine: idle, teaching, relocalizing, repeating, finished, aborted.
// Pure: the caller feeds it each frame's time, detections and (when known) pose, and sends the
// command it returns to the vehicle. It never waits and never talks to hardware.

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "semvtr/core/config.hpp"
#include "semvtr/core/flicker_filter.hpp"
#include "semvtr/core/funnel_controller.hpp"
#include "semvtr/core/label_vote.hpp"
#include "semvtr/core/odometer.hpp"
#include "semvtr/core/sequence_matcher.hpp"
#include "semvtr/core/similarity.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr {

enum class MissionState { idle, teaching, relocalizing, repeating, finished, aborted };
std::string_view to_string(MissionState state);

// Turns a stream of frames into keyframes: one every keyframe_interval_s, scenes with too few
// objects skipped, detections filtered.
class TeachRecorder {
 public:
  TeachRecorder(std::string name, CameraSize camera, const Config& config);
  // A keyframe when this frame makes one (the caller stores it), else empty.
  std::optional<Keyframe> observe(double t_s, const std::vector<Detection>& detections,
                                  const VehicleState& vehicle = {});
  const Route& route() const { return route_; }
  Route take_route() { return std::move(route_); }

 private:
  Config config_;
  LabelVote labels_;
  Odometer odometer_;
  Route route_;
  std::optional<double> start_s_, last_keyframe_s_;
};

// A stretch of a taught route where the detector saw too little to keep keyframes coming: a
// repeat has nothing to follow there, and the operator should teach it past more objects.
struct BlindStretch {
  KeyframeIndex after;          // the last keyframe before it
  double from_s = 0, to_s = 0;  // teach time, seconds
};

// Runs of consecutive keyframes more than blind_gap_keyframes intervals apart (joined across one
// quick pair, often a false detection) lasting at least blind_min_s.
std::vector<BlindStretch> blind_stretches(const Route& route, const MissionConfig& config);

// Per keyframe, the taught path from it to the route's end with no turn counted (the keyframes'
// odometer less turn_m_per_rad per radian the taught heading turned between them): what a repeat's
// path flown must cover from there. Empty when a keyframe has no odometer reading.
std::vector<double> taught_path_to_end(const Route& route, double turn_m_per_rad);

// What one repeat step decided and why, for the vehicle, the log and the operator.
struct RepeatStep {
  MissionState state = MissionState::relocalizing;
  VelocityCommand command;
  Scene scene;                            // the filtered scene of this frame (the matcher's)
  std::optional<MatchResult> match;       // the latest match, held between observations
  bool observation = false;               // this frame was an observation (match is new)
  std::optional<KeyframeIndex> keyframe;  // current best keyframe (held between observations)
  bool localized = false;
  ControlOutput control;
  // Near the end: the matched objects' size against the end's reference (median_scale_ratio).
  std::optional<double> end_scale;
  double compass_bias_rad = 0;  // taken off the vehicle's heading this frame (compass_bias.hpp)
  std::string event;            // "localized", "lost", "finished", ... when it changed
};

// Relocalizes and repeats one route.
class Repeater {
 public:
  Repeater(std::shared_ptr<const Route> route, const Config& config);
  // vehicle: its own heading (sharpens the lateral offset) and altitude (held as taught), when known.
  RepeatStep observe(double t_s, const std::vector<Detection>& detections, const VehicleState& vehicle = {});

  MissionState state() const { return state_; }
  const SequenceMatcher& matcher() const { return matcher_; }
  const Route& route() const { return *route_; }
  const Config& config() const { return config_; }
  // Share of the route behind the current keyframe, 0..1.
  double progress() const;

 private:
  RepeatStep finish(RepeatStep step, std::string event);
  void measure_end_size(const MatchResult& match, const Scene& scene, const VehicleState& vehicle,
                        std::optional<double>& scale);
  bool end_confirmed(const MatchResult& match, bool trend_at_end);
  bool trend_at_end(const VehicleState& vehicle) const;
  bool facing_as_taught(KeyframeIndex i, std::optional<double> heading_rad) const;
  bool beside_the_path() const;
  KeyframeIndex steered() const;
  ControlOutput search_control(double t_s, const VehicleState& vehicle) const;
  bool turning_at_start(double t_s, const VehicleState& vehicle) const;
  void track_search_drift(double t_s, const VehicleState& vehicle, bool localized);
  double lost_allowance_s() const;
  // The end by the path flown where the end zone stays blind (MissionConfig::end_blind_max_m,
  // mission_blind_end.cpp).
  void note_blind_end(double t_s, const MatchResult& match, const Scene& scene, const VehicleState& vehicle,
                      bool end_sized);
  bool blind_end_reached(const VehicleState& vehicle) const;
  bool flying_blind_to_end(double t_s) const;

  std::shared_ptr<const Route> route_;
  Config config_;
  std::vector<BlindStretch> blind_;  // where the teach saw too little
  Scene end_scene_;                  // the last keyframe completed by the end zone's others: the end's size reference
  bool end_look_alikes_;             // the route saw look-alikes near its end (look_alikes.hpp)
  bool end_needs_lateral_;           // ... and they need a lateral estimate there: none, no end
  SequenceMatcher matcher_;
  FunnelController controller_;
  FlickerFilter flicker_;
  LabelVote labels_;
  Odometer odometer_;
  Odometer flown_;       // metres flown, turns not counted: the end's size trend reads against it
  EndTrend end_trend_;   // the end's size over the path flown near it
  CompassBias compass_;  // the heading's bias against the teach's, learnt from the lateral estimates
  MissionState state_ = MissionState::relocalizing;
  std::optional<double> start_s_, last_observation_s_, last_localized_s_, last_frame_s_;
  std::optional<double> track_start_s_;  // when the repeat last relocalized (its track began)
  WorldVelocity moved_;                  // metres moved since the search began (own velocity, integrated)
  std::optional<KeyframeIndex> keyframe_;
  int end_streak_ = 0;
  std::uint32_t scale_seen_ = 0;  // newest in bit 0: measuring observations near the end at its taught size
  bool at_end_size_ = false;      // the last observation was one of them
  bool trend_end_ = false;        // the last observation had flown as far as the size trend puts the end
  int last_before_end_ = -1;      // the last localized index short of the end zone
  LateralOffset last_lateral_;    // the controller's last lateral offset estimate
  // The last match on the path near the end, for the end by the path flown from it.
  struct BlindEndFix {
    double t_s = 0, flown_m = 0, to_end_m = 0;
  };
  std::vector<double> to_end_m_;  // taught_path_to_end (empty: off)
  std::optional<BlindEndFix> blind_fix_;
  int unsized_views_ = 0;  // observations in a row that read no size of the end's objects
  bool end_seen_ = false;  // ... and whether one did since the last match far from the end
};

// The whole mission: commands in, commands to the vehicle out.
class Mission {
 public:
  explicit Mission(Config config = {});

  void start_teach(std::string name, CameraSize camera);
  // Ends teaching and hands over the route (the caller saves it). Throws if not teaching.
  Route finish_teach();
  // Ends teaching as aborted (e.g. the route could not be stored) and hands over what was
  // recorded, as finish_teach does; reason() then says what failed. Throws if not teaching.
  Route abort_teach(std::string reason);
  void start_repeat(std::shared_ptr<const Route> route);
  void start_repeat(std::shared_ptr<const Route> route, const Config& config);
  // Abort to hover from any active state.
  void stop(std::string reason = "stopped by the operator");

  struct Step {
    MissionState state = MissionState::idle;
    VelocityCommand command;           // hover unless repeating
    std::optional<Keyframe> keyframe;  // teaching: a keyframe recorded by this frame
    std::optional<RepeatStep> repeat;  // repeating: what the repeater decided
  };
  Step observe(double t_s, const std::vector<Detection>& detections, const VehicleState& vehicle = {});

  MissionState state() const { return state_; }
  const std::string& reason() const { return reason_; }  // why it finished or aborted
  const Config& config() const { return config_; }
  const Repeater* repeater() const { return repeater_.get(); }
  const TeachRecorder* recorder() const { return recorder_.get(); }

 private:
  Config config_;
  MissionState state_ = MissionState::idle;
  std::string reason_;
  std::unique_ptr<TeachRecorder> recorder_;
  std::unique_ptr<Repeater> repeater_;
};

}  // namespace semvtr
