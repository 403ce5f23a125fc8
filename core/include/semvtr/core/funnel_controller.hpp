#pragma once
// Funnel lane + virtual funnel lane heading controller (method.md, "Funnel-lane control").
// Image x is normalised to u / width - 0.5. theta > 0 means "turn right" (clockwise), so the
// yaw-rate command (counter-clockwise positive) is -theta.

#include <memory>
#include <optional>
#include <vector>

#include "semvtr/core/config.hpp"
#include "semvtr/core/lateral_offset.hpp"
#include "semvtr/core/similarity.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr {

// The funnel response of one landmark: c now, d in the keyframe (normalised image x).
// gain * min(c, phi) if c > 0 and c > d; gain * max(c, phi) if c < 0 and c < d; else 0,
// with phi = (c - d) / sqrt(2).
double funnel_landmark(double c, double d, double gain);
// Mean of the left-edge, centre and right-edge responses of one matched object.
double funnel_object(const Box& now, const Box& taught, double image_width, double gain);

// Why the controller turned: one matched object's share.
struct ObjectContribution {
  int current = -1;     // index in the current scene
  int keyframe = -1;    // the keyframe it was compared with (the matched one)
  int taught = -1;      // index in that keyframe's scene
  double theta = 0;     // its funnel response
  double vertical = 0;  // its normalised vertical offset (now - taught), down positive
  double offset = 0;    // its normalised horizontal centre offset (now - taught), right positive
};

struct ControlOutput {
  VelocityCommand command;
  double theta_funnel = 0;      // funnel term over the compare window
  double theta_virtual = 0;     // virtual funnel term over the look-ahead window
  double theta_total = 0;       // a * funnel + (1 - a) * virtual
  double vertical_error = 0;    // mean normalised vertical offset of matched objects
  LateralOffset lateral;        // the camera's sideways offset from the matched keyframe's
  int lateral_experience = -1;  // whose scene gave `lateral`: one of the route's experiences, -1 the teach
  int funnel_keyframes = 0;     // keyframes in the compare window that had a match
  bool localized = false;
  std::vector<ObjectContribution> explanation;  // for the matched keyframe
};

// The turn from the vehicle's heading to the heading taught `lead` keyframes after `matched`
// (the last keyframe at most); empty when either heading is unknown.
std::optional<double> turn_to_heading_ahead(const Route& route, KeyframeIndex matched, int lead,
                                            std::optional<double> heading_rad);

class FunnelController {
 public:
  using Config = ControllerConfig;  // its section of semvtr::Config, "controller" in JSON

  // Precomputes the taught path's own turning (the virtual lane) and its look-alikes once per route.
  FunnelController(std::shared_ptr<const Route> route, ControllerConfig controller, SimilarityConfig similarity,
                   CameraLens lens);

  // The command for the current (filtered) scene, localized at keyframe `matched`. With the
  // vehicle's heading (and the keyframe's), the lateral offset needs no depth spread; with its
  // altitude (and the keyframe's), the taught altitude is held. experience: the route's
  // experience the matcher followed there (MatchResult::experience; -1 the teach), which gives
  // the lateral offset where the teach gives none (ControllerConfig::lateral_from_experience).
  ControlOutput control(const Scene& current, KeyframeIndex matched, const VehicleState& vehicle = {},
                        int experience = -1) const;
  // Not localized: rotate on the spot, never fly forward blind.
  ControlOutput search() const;

  // theta_virtual alone: the mean turn of the taught path's next lookahead_window steps
  double virtual_theta(KeyframeIndex matched) const;
  // theta_image(current, keyframe i): mean funnel response of the objects matched with i;
  // `matched_objects` receives how many matched (0: the value is 0 and carries no information).
  // With the vehicle's heading (and the keyframe's), objects are paired as the camera would see
  // them turned to the keyframe's heading (pair_turned).
  double image_theta(const Scene& current, KeyframeIndex i, int* matched_objects = nullptr,
                     std::vector<ObjectContribution>* explanation = nullptr,
                     std::optional<double> heading_rad = std::nullopt) const;

 private:
  // Whether `keyframe` was taught facing within the compare window's heading limits of the camera
  // and of the matched keyframe.
  bool in_compare_window(const Keyframe& keyframe, std::optional<double> heading_rad, const Keyframe& matched) const;
  // Each keyframe completed by its neighbours: the lateral offset's reference.
  std::vector<Scene> lateral_references(const std::vector<Keyframe>& keyframes) const;
  // The offset from the teach's reference, else from the experience's (its index in `source`).
  LateralOffset lateral_offset(const Scene& current, KeyframeIndex matched, const VehicleState& vehicle, int experience,
                               int& source) const;

  std::shared_ptr<const Route> route_;
  ControllerConfig config_;
  SimilarityConfig similarity_;
  CameraLens lens_;
  std::vector<double> virtual_prefix_;         // prefix sums of theta_image(kf_i, kf_i+1)
  std::vector<int> virtual_count_;             // prefix counts of steps that had matches
  std::vector<Scene> lateral_reference_;       // per keyframe: it completed by its neighbours
  std::vector<std::vector<int>> look_alikes_;  // per keyframe: classes seen twice near it (empty: off)
  // The same two per experience, from its own keyframes (empty unless lateral_from_experience).
  struct ExperienceReference {
    std::vector<Scene> scenes;
    std::vector<std::vector<int>> look_alikes;
  };
  std::vector<ExperienceReference> experience_reference_;
};

}  // namespace semvtr
