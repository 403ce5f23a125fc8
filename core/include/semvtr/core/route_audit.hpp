#pragma once
// The route audit: before a route is flown, where its repeat will struggle, from the taught
// keyframes alone. Three kinds of weak stretch:
//   blind        the teach saw too little to keep keyframes coming (blind_stretches, mission.hpp)
//   few_objects  keyframes with too few objects for the matcher to be sure of
//   look_alike   keyframes that score against a far part of the route like against their own
//                neighbours: the relocalizer may fix there, or cannot tell the two apart
// The look-alikes come from the route's self-similarity, scored with the sequence matcher's own
// cells (each keyframe's detections and heading taken as an observation), so the audit
// predicts what the matcher will confuse. Pure: no I/O; O(N^2) in keyframes at worst, sparse.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "semvtr/core/config.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr {

enum class AuditSeverity { info, warning, severe };
std::string_view to_string(AuditSeverity severity);

enum class AuditFindingKind { blind, few_objects, look_alike };
std::string_view to_string(AuditFindingKind kind);

// One weak stretch of the route.
struct AuditFinding {
  AuditFindingKind kind = AuditFindingKind::look_alike;
  AuditSeverity severity = AuditSeverity::info;
  int first = 0, last = 0;  // keyframes, inclusive
  // look_alike: the far keyframes it scores like (where the matcher may believe it is).
  int like_first = -1, like_last = -1;
  // look_alike: the highest far line score over the stretch and its neighbours' line score
  // there (0..1); few_objects: the mean object count; blind: the seconds it lasted.
  double score = 0, reference = 0;
  std::string what;    // one line: what was found, in the operator's words
  std::string action;  // what to do: teach past more objects, slow down, add a landmark
};

// The self-similarity matrix for a picture: rows are taught keyframes, columns keyframes taken
// as observations, each cell the matcher's score (0..1), the maximum over bin x bin keyframes.
struct SelfSimilarity {
  int keyframes = 0;          // of the route
  int bin = 1;                // keyframes per cell, either way
  int cells = 0;              // cells per side: ceil(keyframes / bin)
  std::vector<float> values;  // cells * cells, row-major
};

struct RouteAudit {
  // The thresholds of the audit. The matcher's own values (window, min_score, min_margin,
  // cell_floor, heading gate, relocalize_min_objects) and the blind stretches' (mission.blind_*)
  // come from the semvtr::Config the route is audited with.
  struct Config {
    // Keyframes two places must be apart along the route to be two places; nearer ones are one
    // stretch seen from a little further on (the matcher's plateau_radius default: 60).
    int min_separation_keyframes = 60;
    // A far place's line score / the neighbours' line score from which a keyframe is a
    // look-alike: info from info_ratio; warning from 1 / matcher.min_margin (the matcher will
    // not localize there: slow, or lost); severe from severe_ratio (as alike as its own
    // neighbours: the matcher may fix on the far place). Unitless, > 0.
    double info_ratio = 0.75;
    double severe_ratio = 1.0;
    // A look-alike (or few-object) stretch: flagged keyframes with gaps of at most merge_gap
    // keyframes, at least min_stretch_keyframes of them at the stretch's severity.
    int merge_gap_keyframes = 5;
    int min_stretch_keyframes = 3;
    // Keyframes with fewer objects than this count as few (2: lone objects) ...
    int few_objects = 2;
    // ... in a run of at least this many keyframes (~1.8 s at the default keyframe interval).
    int few_min_keyframes = 10;
    // A few-object stretch is a warning when most of its keyframes have fewer objects than
    // matcher.relocalize_min_objects (a lost repeat cannot relocalize there), and severe when
    // such a stretch is also at least this long (keyframes); else info.
    int few_severe_keyframes = 50;
    // A blind stretch is a warning, severe from this long (seconds of teach time).
    double blind_severe_s = 10.0;
    // Routes up to this many keyframes are audited cell by cell; a longer one at every
    // ceil(keyframes / this)-th keyframe (3000 keyframes: every 4th), to bound the O(N^2) work.
    int full_resolution_keyframes = 750;
    // Cells per side of the matrix for the picture, at most (the route binned to fit).
    int matrix_cells = 200;
  };

  std::vector<AuditFinding> findings;  // by first keyframe, then kind
  SelfSimilarity matrix;
  // Per keyframe (as an observation): the velocity-1 line score of its neighbours (the better
  // of one keyframe before and after), the best far line score and where (-1: none).
  std::vector<float> neighbour_score, far_score;
  std::vector<int> far_keyframe;

  // The worst severity found; empty for a route without findings.
  std::optional<AuditSeverity> worst() const;
  bool severe() const { return worst() == AuditSeverity::severe; }
};

// Audits `route` as a repeat with `config` would fly it. The line through taught keyframe i
// and keyframe j (as the newest observation) is the matcher's velocity-1 line: the mean of the
// cells (i - t, j - t), t < matcher.window (fewer near the route's start); past
// full_resolution_keyframes, of every stride-th of those cells.
RouteAudit audit_route(const Route& route, const Config& config, const RouteAudit::Config& audit = {});

// Strict JSON: every key optional, an unknown key, a wrong type or a value out of range throws
// JsonError naming the key (e.g. "few_objects: must be >= 1, got 0").
RouteAudit::Config audit_config_from_json(const nlohmann::json& json, const std::string& origin = {});
nlohmann::json to_json(const RouteAudit::Config& config);
// The audit as served by `semvtr route audit` and GET /api/routes/{id}/audit (docs/api.md):
// worst, findings, the matrix (values scaled to 0..255 integers).
nlohmann::json to_json(const RouteAudit& audit);

}  // namespace semvtr
