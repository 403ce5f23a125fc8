#include "semvtr/drone/world.hpp"

#include <array>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "detail/picture.hpp"
#include "semvtr/core/coco.hpp"
#include "semvtr/core/json_reader.hpp"

namespace semvtr {
namespace {

using nlohmann::json;

// Every value is read with the key path that led to it (JsonReader), so that an error names the
// file and the key; the shapes below are a world's own.
constexpr Range kPositive = Range::above(0);
constexpr std::array<std::pair<Appearance::Facing, const char*>, 2> kFacings = {{
    {Appearance::Facing::camera, "camera"},
    {Appearance::Facing::yaw, "yaw"},
}};

std::vector<double> numbers(const JsonReader& n, std::size_t count) {
  const std::string what = "expected an array of " + std::to_string(count) + " numbers";
  if (!n.json().is_array() || n.json().size() != count) n.fail(what);
  std::vector<double> out;
  for (const auto& e : n.json()) {
    if (!e.is_number()) n.fail(what);
    out.push_back(e.get<double>());
  }
  return out;
}
Point2 point2(const JsonReader& n) {
  const auto v = numbers(n, 2);
  return {v[0], v[1]};
}
Point3 point3(const JsonReader& n) {
  const auto v = numbers(n, 3);
  return {v[0], v[1], v[2]};
}
std::string coco_class(const JsonReader& n) {
  std::string name = n.string();
  if (!coco_class_id(name)) n.fail("\"" + name + "\" is not a COCO class name");
  return name;
}

Arena read_arena(const JsonReader& n) {
  Arena a;
  a.min = point2(n.at("min"));
  a.max = point2(n.at("max"));
  if (!(a.min.x < a.max.x && a.min.y < a.max.y)) n.at("max").fail("must exceed arena.min in x and y");
  a.ceiling_m = n.at("ceiling_m").number(kPositive);
  return a;
}

Wall read_wall(const JsonReader& n, std::size_t index) {
  Wall w;
  w.id = n.has("id") ? n.at("id").string() : "walls[" + std::to_string(index) + "]";
  w.from = point2(n.at("from"));
  w.to = point2(n.at("to"));
  w.height_m = n.at("height_m").number(kPositive);
  return w;
}

WorldObject read_object(const JsonReader& n) {
  WorldObject o;
  o.id = n.at("id").string();
  o.class_name = coco_class(n.at("class"));
  o.class_id = *coco_class_id(o.class_name);
  o.position = point3(n.at("position"));
  const JsonReader size = n.at("size");
  o.size = point3(size);
  if (!(o.size.x > 0 && o.size.y > 0 && o.size.z > 0)) size.fail("expected 3 positive numbers");
  o.yaw_deg = n.at("yaw_deg").number();
  o.detectability = n.at("detectability").number(Range::within(0, 1));
  return o;
}

// The Debian packages whose pictures an appearance image may name as PACKAGE:PATH.
struct PicturePackage {
  const char* prefix;
  const char* directory;
  const char* debian_package;
};
constexpr PicturePackage kPicturePackages[] = {
    {"tuxpaint", "/usr/share/tuxpaint/stamps/", "tuxpaint-stamps-default"},
    {"darknet", "/usr/share/darknet/data/", "darknet"},
    {"opencv", "/usr/share/doc/opencv-doc/examples/data/", "opencv-doc"},
};

// Loads each picture file once per world: objects showing the same image share its pixels.
using PictureCache = std::map<std::string, std::shared_ptr<const Picture>>;

std::shared_ptr<const Picture> load_picture(const JsonReader& n, const std::string& object_id,
                                            const std::string& source, PictureCache& cache) {
  const std::string spec = n.string();
  std::string path, install;
  const auto colon = spec.find(':');
  if (colon != std::string::npos && colon > 1) {  // "C:\..." is a path, "tuxpaint:..." a package
    const std::string prefix = spec.substr(0, colon);
    const PicturePackage* package = nullptr;
    for (const auto& p : kPicturePackages)
      if (prefix == p.prefix) package = &p;
    if (!package) n.fail("unknown picture package \"" + prefix + "\" (known: tuxpaint, darknet, opencv)");
    path = package->directory + spec.substr(colon + 1);
    install = std::string(" (install the Debian package ") + package->debian_package + ")";
  } else {
    path = (std::filesystem::path(source).parent_path() / spec).string();
  }
  if (const auto it = cache.find(path); it != cache.end()) return it->second;
  try {
    return cache[path] = read_picture(path);
  } catch (const std::runtime_error& e) {
    n.fail("the picture of object \"" + object_id + "\": " + e.what() + install);
  }
}

Appearance read_appearance(const JsonReader& n, const std::string& object_id, const std::string& source,
                           PictureCache& cache) {
  Appearance a;
  a.image = n.at("image").string();
  a.facing = n.at("facing").choice(kFacings);
  a.picture = load_picture(n.at("image"), object_id, source, cache);
  return a;
}

// Bounds that catch typos (an exposure of 45 for 0.45) while allowing any plausible room.
constexpr double kMaxLightGain = 20, kMaxNoiseSigma = 255;

Lighting read_lighting(const JsonReader& n) {
  Lighting l;
  if (n.has("exposure")) l.exposure = n.at("exposure").number(Range::above(0, kMaxLightGain));
  if (n.has("tint")) {
    const JsonReader tint = n.at("tint");
    numbers(tint, 3);  // the shape, then each value's range
    for (int i = 0; i < 3; ++i) l.tint[i] = tint.at(i).number(Range::within(0, kMaxLightGain));
  }
  if (n.has("spots")) {
    const JsonReader list = n.at("spots");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const JsonReader s = list.at(i).object();
      Spot spot;
      spot.position = point2(s.at("position"));
      spot.radius_m = s.at("radius_m").number(kPositive);
      spot.gain = s.at("gain").number(Range::within(0, kMaxLightGain));
      l.spots.push_back(spot);
    }
  }
  if (n.has("noise_sigma")) l.noise_sigma = n.at("noise_sigma").number(Range::within(0, kMaxNoiseSigma));
  return l;
}

CameraModel read_camera(const JsonReader& n) {
  CameraModel c;
  c.width_px = n.at("width_px").integer(Range::within(1, 100000));
  c.height_px = n.at("height_px").integer(Range::within(1, 100000));
  c.hfov_deg = n.at("hfov_deg").number(Range::within(1, 179));
  c.pitch_deg = n.at("pitch_deg").number(Range::within(-90, 90));
  c.fps = n.at("fps").number(kPositive);
  if (n.has("latency_ms")) c.latency_ms = n.at("latency_ms").number(Range::within(0, 10000));
  return c;
}

DetectorModel read_detector(const JsonReader& n) {
  DetectorModel d;
  d.rate_hz = n.at("rate_hz").number(kPositive);
  d.recall = n.at("recall").number(Range::within(0, 1));
  d.min_box_px = n.at("min_box_px").number(Range::within(0, 1e6));
  d.min_visible_fraction = n.at("min_visible_fraction").number(Range::within(0, 1));
  d.bbox_sigma = n.at("bbox_sigma").number(Range::within(0, 10));
  const JsonReader conf = n.at("confidence").object();
  d.confidence.mean = conf.at("mean").number(Range::within(0, 1));
  d.confidence.sigma = conf.at("sigma").number(Range::within(0, 10));
  d.false_positives_per_frame = n.at("false_positives_per_frame").number(Range::within(0, 1000));
  if (n.has("confusions")) {
    const JsonReader list = n.at("confusions");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const JsonReader c = list.at(i).object();
      d.confusions.push_back({coco_class(c.at("from")), coco_class(c.at("to")), c.at("p").number(Range::within(0, 1))});
    }
  }
  if (n.has("class_recall")) {
    const JsonReader map = n.at("class_recall").object();
    for (const std::string& name : map.keys()) {
      const JsonReader entry = map.at(name);
      if (!coco_class_id(name)) entry.fail("\"" + name + "\" is not a COCO class name");
      d.class_recall[name] = entry.number(Range::within(0, 1));
    }
  }
  return d;
}

VehicleModel read_vehicle(const JsonReader& n) {
  VehicleModel v;
  v.max_speed_mps = n.at("max_speed_mps").number(kPositive);
  v.max_yaw_rate_dps = n.at("max_yaw_rate_dps").number(kPositive);
  v.response_time_s = n.at("response_time_s").number(Range::within(0, 100));
  v.drift_sigma_mps = n.at("drift_sigma_mps").number(Range::within(0, 100));
  v.radius_m = n.at("radius_m").number(Range::within(0, 100));
  return v;
}

TeachSpec read_teach(const JsonReader& n) {
  TeachSpec t;
  const JsonReader path = n.at("path");
  for (std::size_t i = 0; i < path.size(); ++i) t.path.push_back(point2(path.at(i)));
  if (t.path.size() < 2) path.fail("expected at least 2 waypoints");
  t.altitude_m = n.at("altitude_m").number(kPositive);
  t.speed_mps = n.at("speed_mps").number(kPositive);
  t.corner_radius_m = n.at("corner_radius_m").number(Range::within(0, 1000));
  return t;
}

RepeatSpec read_repeat(const JsonReader& n) {
  RepeatSpec r;
  r.start_radius_m = n.at("start_radius_m").number(Range::within(0, 1e6));
  const JsonReader alts = n.at("altitudes_m");
  for (std::size_t i = 0; i < alts.size(); ++i) r.altitudes_m.push_back(alts.at(i).number(kPositive));
  if (r.altitudes_m.empty()) alts.fail("expected at least one altitude");
  r.random_heading = n.at("random_heading").boolean();
  r.success_radius_m = n.at("success_radius_m").number(kPositive);
  r.time_limit_factor = n.at("time_limit_factor").number(kPositive);
  return r;
}

}  // namespace

double DetectorModel::class_recall_of(const std::string& class_name) const {
  const auto it = class_recall.find(class_name);
  return it == class_recall.end() ? 1.0 : it->second;
}

bool World::has_pictures() const {
  if (render.lighting) return true;
  for (const auto& o : objects)
    if (o.appearance) return true;
  return false;
}

World parse_world(const json& j, std::string source) {
  const JsonReader root = JsonReader(j, "", source).object();
  World w;
  w.source = source;
  w.format = root.at("format").string();
  if (w.format != "semvtr-world/1") root.at("format").fail("expected \"semvtr-world/1\", got \"" + w.format + "\"");
  if (root.has("name")) w.name = root.at("name").string();
  if (root.has("description")) w.description = root.at("description").string();
  w.arena = read_arena(root.at("arena").object());
  if (root.has("walls")) {
    const JsonReader walls = root.at("walls");
    for (std::size_t i = 0; i < walls.size(); ++i) w.walls.push_back(read_wall(walls.at(i).object(), i));
  }
  const JsonReader objects = root.at("objects");
  std::set<std::string> ids;
  PictureCache pictures;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    w.objects.push_back(read_object(objects.at(i).object()));
    if (objects.at(i).has("appearance"))
      w.objects.back().appearance =
          read_appearance(objects.at(i).at("appearance").object(), w.objects.back().id, source, pictures);
    if (!ids.insert(w.objects.back().id).second)
      objects.at(i).at("id").fail("\"" + w.objects.back().id + "\" is not unique");
  }
  w.camera = read_camera(root.at("camera").object());
  w.detector = read_detector(root.at("detector").object());
  w.vehicle = read_vehicle(root.at("vehicle").object());
  w.teach = read_teach(root.at("teach").object());
  w.repeat = read_repeat(root.at("repeat").object());
  if (root.has("render")) {
    const JsonReader render = root.at("render").object();
    if (render.has("lighting")) w.render.lighting = read_lighting(render.at("lighting").object());
  }
  return w;
}

World load_world(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the world file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {  // a syntax error, or a number beyond a double (406)
    throw std::invalid_argument(path + ": not valid JSON: " + e.what());
  }
  return parse_world(j, path);
}

World world_named(const std::string& spec) {
  constexpr std::string_view prefix = "builtin:";
  if (spec.starts_with(prefix)) return builtin_world(spec.substr(prefix.size()));
  if (spec.find('/') != std::string::npos || spec.ends_with(".json")) return load_world(spec);
  return builtin_world(spec);
}

}  // namespace semvtr
