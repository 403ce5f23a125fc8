#pragma once
// The change report: after a repeat, what became of the objects the route was taught with.
// For each taught object (a track: one class's boxes along consecutive keyframes, one physical
// object the teach saw many times) it says whether the repeat saw it where taught, displaced
// (same class near but clearly off the taught box), or not at all though it flew past it
// (missing); and which objects the repeat saw persistently that the route does not know (new).
// Over several repeats of one route, objects missing again and again are flagged with the
// stretches whose matching relies on them. Pure: plain values in, plain values out.
//
// A repeat tick counts when its match was fresh and localized: its keyframe tells which taught
// boxes the camera should see, its (filtered) detections what it saw.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "semvtr/core/types.hpp"

namespace semvtr {

enum class ObjectChange { as_taught, displaced, missing, not_viewed };
std::string_view to_string(ObjectChange change);

// One repeat tick as the report reads it: where the repeat believed it was, what it saw.
struct ChangeTick {
  double t_s = 0;
  KeyframeIndex keyframe;             // the localized match of this tick
  std::vector<Detection> detections;  // filtered as the matcher saw them (filter_detections)
  // The vehicle's own altitude and heading estimates, when it reported them.
  std::optional<double> altitude_m, heading_rad;
};

// One taught object: a class's boxes over keyframes first..last (gaps of a few keyframes where
// the detector missed it in between).
struct TaughtObject {
  int id = 0;  // index in ChangeReport::objects; the same route gives the same ids
  int class_id = -1;
  std::string class_name;
  int first = 0, last = 0;  // keyframes, inclusive
  int keyframes = 0;        // keyframes that hold one of its boxes
  int keyframe = 0;         // a keyframe in the middle of its span that holds a box of it ...
  Box box;                  // ... and that box
  // The repeat's verdict and the ticks behind it: ticks matched to a keyframe of its span
  // (expected), of which it was seen where taught, seen off it; the others it was not seen.
  ObjectChange change = ObjectChange::not_viewed;
  int expected = 0, as_taught = 0, displaced = 0;
  // Over its sightings: the centre offset of the median x and y offsets (in taught box sizes,
  // after each tick's common shift) and the median size ratio (repeat / taught); the verdict
  // "displaced" when these are not where taught (place_offset, place_scale). 0 and 1 unseen.
  double offset = 0, scale = 1;
};

// A persistent object of the repeat that matches no taught object near it.
struct NewObject {
  int class_id = -1;
  std::string class_name;
  int first = 0, last = 0;  // keyframes of the ticks it was seen at (the matched ones)
  int ticks = 0;            // ticks it was seen in
  Box box;                  // as first seen
};

// A stretch of stretch_keyframes keyframes and what happened to the objects seen there.
struct ChangeStretch {
  int first = 0, last = 0;  // keyframes, inclusive
  int ticks = 0;            // repeat ticks matched to it: 0 when the repeat never flew it
  int as_taught = 0, displaced = 0, missing = 0, not_viewed = 0, new_objects = 0;
  std::vector<int> objects;  // ids of the taught objects with a box in it
};

struct ChangeReport {
  struct Config {
    // Keyframes per stretch of the report (50: ~9 s of teach at the default keyframe interval).
    int stretch_keyframes = 50;
    // Tracking a taught object along keyframes: boxes of one class whose IoU, both grown by
    // track_grow about their centres, is at least track_iou are one object, across gaps of up to
    // track_gap_keyframes keyframes where the detector missed it.
    float track_grow = 1.5f;
    float track_iou = 0.2f;
    int track_gap_keyframes = 5;
    // A track in fewer keyframes is a false positive of the teach, not a taught object.
    int min_track_keyframes = 5;
    // A tick matched to keyframe k expects the objects whose span, widened by this many
    // keyframes, holds k (the matched keyframe wobbles by a few), each at its box nearest k.
    int keyframe_slack = 2;
    // Seen where taught: the detection's centre within place_offset taught box sizes of the
    // taught centre (after the tick's common shift, below) and its size within a factor of
    // place_scale. Displaced: not so, but within near_offset box sizes plus near_image of the
    // image width, and a factor of near_scale. Farther is another object (maybe a new one).
    double place_offset = 0.6;
    double place_scale = 1.6;
    double near_offset = 3.0;
    double near_image = 0.15;
    double near_scale = 3.0;
    // Boxes smaller than this (pixels) count as this big when offsets are measured.
    double min_box_px = 8.0;
    // A repeat off the taught path shifts every box alike: with at least this many objects seen
    // at a tick, their median offset is taken off each (0: never).
    int shift_min_pairs = 3;
    // An object expected in fewer ticks than this was not viewed; seen (where taught or off
    // it) in fewer than missing_seen_share of its expected ticks, missing; else displaced when
    // the median of its sightings is not where taught (above), else as taught.
    int min_expected_ticks = 4;
    double missing_seen_share = 0.2;
    // A new object: unmatched detections of one class tracked over ticks (as the keyframes, with
    // gaps of up to track_gap_keyframes ticks), in at least min_new_ticks ticks.
    int min_new_ticks = 5;
    // Only a view like the taught one tells where an object is: a tick at more than this
    // altitude (metres) or heading (degrees) from its keyframe's, when both are known, is not
    // read (a repeat starts off the taught height and turns towards the route first; 0: off).
    double max_altitude_diff_m = 0.2;
    double max_heading_diff_deg = 15.0;
    // A detection near (as above) a box of its class within this many keyframes of the match is
    // a taught object seen from elsewhere, not a new one.
    int new_window_keyframes = 10;
  };

  std::vector<TaughtObject> objects;   // by first keyframe
  std::vector<NewObject> new_objects;  // by first keyframe
  std::vector<ChangeStretch> stretches;
  int keyframes = 0;      // of the route
  int ticks = 0;          // localized repeat ticks read
  int ignored_ticks = 0;  // ticks whose keyframe is outside the route
  int unlike_ticks = 0;   // ticks not read for a view unlike the keyframe's (altitude, heading)
  int count(ObjectChange change) const;
};

// The taught objects of a route (TaughtObject with only class, span and keyframes set) and, per
// keyframe, per object of its scene, the object id (-1: a box of no track).
struct TaughtTracks {
  std::vector<TaughtObject> objects;
  std::vector<std::vector<int>> object_of;  // [keyframe][scene object]
};
TaughtTracks taught_tracks(const Route& route, const ChangeReport::Config& config = {});

// The change report of one repeat of `route`.
ChangeReport change_report(const Route& route, const std::vector<ChangeTick>& ticks,
                           const ChangeReport::Config& config = {});

// Several repeats of one route (their reports, each from change_report on that route).
struct ChangeHistory {
  struct Config {
    // Flagged: missing in at least min_missing repeats and in at least missing_share of the
    // repeats that viewed it.
    int min_missing = 2;
    double missing_share = 0.5;
    // A stretch relies on an object when its boxes are at least this share of all the taught
    // boxes in the stretch's keyframes.
    double reliance_share = 0.1;
  };
  struct Reliance {
    int stretch = 0;  // index into the stretches
    int first = 0, last = 0;
    double share = 0;  // of the stretch's taught boxes that are this object's
  };
  struct Object {
    int id = 0;
    std::string class_name;
    int first = 0, last = 0;
    int viewed = 0, missing = 0, displaced = 0, as_taught = 0;  // repeats
    bool flagged = false;
    std::vector<Reliance> relied_on_by;  // stretches (only for flagged objects)
  };
  int repeats = 0;
  std::vector<Object> objects;  // every taught object, by id
  std::vector<int> flagged;     // ids of flagged objects
};

// `reports` must all come from `route` (same objects); throws std::invalid_argument otherwise.
ChangeHistory change_history(const Route& route, const std::vector<ChangeReport>& reports,
                             const ChangeReport::Config& report_config = {}, const ChangeHistory::Config& config = {});

// Strict JSON (unknown key, wrong type, out of range: JsonError naming the key).
ChangeReport::Config change_config_from_json(const nlohmann::json& json, const std::string& origin = {});
nlohmann::json to_json(const ChangeReport::Config& config);
nlohmann::json to_json(const ChangeReport& report);
nlohmann::json to_json(const ChangeHistory& history);

}  // namespace semvtr
