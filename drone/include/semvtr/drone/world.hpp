#pragma once
// A simulated place, as described by a world file (`semvtr-world/1`, shared/docs/world-format.md):
// the arena, opaque walls, detectable objects, the camera, the detector's behaviour, the vehicle,
// the taught route and how repeat trials start.
//
// Frame and units: x east, y north, z up, metres. Yaw in degrees in the file and in these structs,
// counter-clockwise from +x (90 faces north). Image coordinates: pixels, origin top-left.

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace semvtr {

struct Point2 {
  double x = 0, y = 0;
  bool operator==(const Point2&) const = default;
};

struct Point3 {
  double x = 0, y = 0, z = 0;
  bool operator==(const Point3&) const = default;
};

// The flyable floor area; leaving it (or rising above the ceiling) fails a trial.
struct Arena {
  Point2 min, max;
  double ceiling_m = 3.0;
};

// An opaque vertical segment standing on the floor; blocks sight and flight.
struct Wall {
  std::string id;  // optional in the file; "walls[i]" when absent
  Point2 from, to;
  double height_m = 0;
};

// Loaded pixels of an appearance image (detail/picture.hpp): shared by every copy of a World, so
// that copying a world copies no pixels; only the renderer reads them.
class Picture;

// A real picture in place of the shaded box, so that a real CNN can read the rendered frames
// (world-format.md, "Pictures for a real detector").
struct Appearance {
  enum class Facing {
    camera,  // a billboard turning about the vertical to face the camera (a round object)
    yaw,     // flat in the object's x-z plane through its centre; read from its -y side, mirrored from behind
  };
  std::string image;  // as written in the file: "tuxpaint:PATH", "darknet:PATH", "opencv:PATH" or a relative path
  Facing facing = Facing::camera;
  std::shared_ptr<const Picture> picture;  // loaded by parse_world; null only in hand-built worlds

  bool operator==(const Appearance& o) const { return image == o.image && facing == o.facing; }
};

// A detectable object: a box standing at `position` (centre of its base), turned by `yaw_deg`.
struct WorldObject {
  std::string id;          // unique within the world
  std::string class_name;  // a COCO class name (file key `class`)
  int class_id = -1;       // its COCO id, from coco_class_id
  Point3 position;         // x, y of the base centre, z of the base
  Point3 size;             // x: width along its own x, y: depth along its own y, z: height
  double yaw_deg = 0;
  double detectability = 1;              // 0..1, how reliably this object is detected at all
  std::optional<Appearance> appearance;  // a picture; without one the renderer draws a shaded box
};

// Pinhole camera with square pixels, on the body origin, pitched about the body's left axis.
struct CameraModel {
  int width_px = 856, height_px = 480;
  double hfov_deg = 80;
  double pitch_deg = 0;  // negative looks down
  double fps = 30;
  // From the camera's exposure to its picture reaching the mission; the telemetry that comes with
  // a frame is current. The default is the Bebop 2's (150-250 ms, docs/bebop.md), so that every
  // simulated figure already pays it; 0: none.
  double latency_ms = 200;
};

struct Confusion {
  std::string from, to;  // COCO class names
  double p = 0;          // probability that `from` is reported as `to`
};

struct DetectorModel {
  double rate_hz = 15;
  double recall = 1;
  double min_box_px = 0;
  double min_visible_fraction = 0;
  double bbox_sigma = 0;  // edge noise, fraction of the box width (left, right) or height
  struct Confidence {
    double mean = 0.8, sigma = 0;  // Gaussian, drawn values clipped to [0.05, 1]
  } confidence;
  double false_positives_per_frame = 0;
  std::vector<Confusion> confusions;           // optional in the file
  std::map<std::string, double> class_recall;  // optional; a class not listed has 1

  double class_recall_of(const std::string& class_name) const;
};

struct VehicleModel {
  double max_speed_mps = 1;
  double max_yaw_rate_dps = 100;
  double response_time_s = 0.25;  // first-order lag of velocity and yaw-rate commands
  double drift_sigma_mps = 0;     // unmodelled motion (air currents), see simulator.hpp
  double radius_m = 0.25;         // for collisions
};

// The route a pilot teaches: waypoints flown in order, facing along the path, corners rounded.
struct TeachSpec {
  std::vector<Point2> path;  // at least 2 waypoints
  double altitude_m = 1.5;
  double speed_mps = 0.2;
  double corner_radius_m = 0;
};

// How repeat trials start and when they count as a success.
struct RepeatSpec {
  double start_radius_m = 0;        // starts uniform in this disc around the first waypoint
  std::vector<double> altitudes_m;  // one of these at random, at least one
  bool random_heading = true;       // else facing along the first segment
  double success_radius_m = 0.5;    // route declared finished within this of the last waypoint
  double time_limit_factor = 4;     // a trial fails after this many times the teach duration
};

// A spotlight: pictures and floor within radius_m of `position` are multiplied by a gain falling
// smoothly (raised cosine) from `gain` at the centre to 1 at the radius.
struct Spot {
  Point2 position;
  double radius_m = 1;
  double gain = 1;
};

// Light on the rendered pixels (file key `render.lighting`).
struct Lighting {
  double exposure = 1;                  // multiplies every pixel; 1 = as photographed
  std::array<double, 3> tint{1, 1, 1};  // r, g, b multipliers
  std::vector<Spot> spots;              // optional in the file
  double noise_sigma = 0;               // Gaussian sensor noise per pixel, 0..255 units
};

struct RenderSpec {
  std::optional<Lighting> lighting;  // absent: the picture as drawn
};

struct World {
  std::string format;  // "semvtr-world/1"
  std::string name, description;
  std::string source;  // where it was loaded from ("builtin:sfu-arena", a path, ...)
  Arena arena;
  std::vector<Wall> walls;
  std::vector<WorldObject> objects;
  CameraModel camera;
  DetectorModel detector;
  VehicleModel vehicle;
  TeachSpec teach;
  RepeatSpec repeat;
  RenderSpec render;  // optional in the file

  // True when an object has an appearance or the world sets render.lighting: the renderer then
  // draws pictures (no text over them) and light; else the flat-shaded boxes with class names.
  bool has_pictures() const;
};

// Reads a world from parsed JSON. Unknown keys are ignored. A missing required key, a wrong type,
// an out-of-range value or a class that is not a COCO name throws std::invalid_argument naming
// `source` and the key path, e.g. "sfu-arena.json: objects[3].size: expected an array of 3 numbers".
// Appearance pictures load here (an image path relative to the world file is taken relative to
// the directory of `source`); a missing, unreadable, empty or fully transparent picture throws
// naming the object and, for PACKAGE: images, the Debian package to install.
World parse_world(const nlohmann::json& json, std::string source);
// Reads a world file; errors (cannot open, not JSON, invalid) throw std::invalid_argument naming
// the path.
World load_world(const std::string& path);
// The world as a `semvtr-world/1` file's JSON, every key the format has (class_recall and
// confusions, appearance and render only when set; `source` is not part of a file): parse_world
// reads it back equal.
nlohmann::json to_json(const World& world);

// The one spelling every command takes for a world: "builtin:NAME" or "NAME" is the built-in
// world NAME, anything with a '/' or ending in ".json" a world file. An unknown name throws
// std::invalid_argument listing the built-in worlds.
World world_named(const std::string& spec);

// Worlds compiled into the product, so that no file is needed at run time.
std::vector<std::string> builtin_world_names();
// Throws std::invalid_argument for a name not in builtin_world_names().
World builtin_world(const std::string& name);
// The paper's arena ("sfu-arena").
World default_world();

}  // namespace semvtr
