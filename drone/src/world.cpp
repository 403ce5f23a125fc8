#include "semvtr/drone/world.hpp"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "detail/picture.hpp"
#include "semvtr/core/coco.hpp"

namespace semvtr {
namespace {

using nlohmann::json;

// A JSON value with the key path that led to it, so that every error can name the key.
class Node {
 public:
  Node(const json& j, const std::string& source, std::string path)
      : j_(j), source_(source), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument(source_ + ": " + (path_.empty() ? "(top level)" : path_) + ": " +
                                what);
  }

  bool has(const char* key) const { return j_.contains(key); }

  Node at(const char* key) const {
    const std::string path = path_.empty() ? key : path_ + "." + key;
    if (!j_.contains(key)) throw std::invalid_argument(source_ + ": " + path + ": missing");
    return Node(j_.at(key), source_, path);
  }
  Node at(std::size_t i) const {
    return Node(j_.at(i), source_, path_ + "[" + std::to_string(i) + "]");
  }

  const json& value() const { return j_; }

  Node object() const {
    if (!j_.is_object()) fail("expected an object");
    return *this;
  }
  std::size_t array_size() const {
    if (!j_.is_array()) fail("expected an array");
    return j_.size();
  }
  double number() const {
    if (!j_.is_number()) fail("expected a number");
    return j_.get<double>();
  }
  double number(double lo, double hi) const {
    const double v = number();
    if (!(v >= lo && v <= hi))
      fail("expected a number in [" + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(v));
    return v;
  }
  double positive() const {
    const double v = number();
    if (!(v > 0)) fail("expected a positive number, got " + fmt(v));
    return v;
  }
  double positive(double hi) const {
    const double v = number();
    if (!(v > 0 && v <= hi)) fail("expected a number in (0, " + fmt(hi) + "], got " + fmt(v));
    return v;
  }
  int positive_integer() const {
    if (!j_.is_number_integer() || j_.get<long long>() <= 0 || j_.get<long long>() > 100000)
      fail("expected a positive integer");
    return j_.get<int>();
  }
  bool boolean() const {
    if (!j_.is_boolean()) fail("expected true or false");
    return j_.get<bool>();
  }
  std::string string() const {
    if (!j_.is_string()) fail("expected a string");
    return j_.get<std::string>();
  }
  std::string coco_class() const {
    std::string name = string();
    if (!coco_class_id(name)) fail("\"" + name + "\" is not a COCO class name");
    return name;
  }
  std::vector<double> numbers(std::size_t n) const {
    const std::string what = "expected an array of " + std::to_string(n) + " numbers";
    if (!j_.is_array() || j_.size() != n) fail(what);
    std::vector<double> out;
    for (const auto& e : j_) {
      if (!e.is_number()) fail(what);
      out.push_back(e.get<double>());
    }
    return out;
  }
  Point2 point2() const {
    const auto v = numbers(2);
    return {v[0], v[1]};
  }
  Point3 point3() const {
    const auto v = numbers(3);
    return {v[0], v[1], v[2]};
  }

 private:
  static std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }

  const json& j_;
  const std::string& source_;
  std::string path_;
};

Arena read_arena(const Node& n) {
  Arena a;
  a.min = n.at("min").point2();
  a.max = n.at("max").point2();
  if (!(a.min.x < a.max.x && a.min.y < a.max.y)) n.at("max").fail("must exceed arena.min in x and y");
  a.ceiling_m = n.at("ceiling_m").positive();
  return a;
}

Wall read_wall(const Node& n, std::size_t index) {
  Wall w;
  w.id = n.has("id") ? n.at("id").string() : "walls[" + std::to_string(index) + "]";
  w.from = n.at("from").point2();
  w.to = n.at("to").point2();
  w.height_m = n.at("height_m").positive();
  return w;
}

WorldObject read_object(const Node& n) {
  WorldObject o;
  o.id = n.at("id").string();
  o.class_name = n.at("class").coco_class();
  o.class_id = *coco_class_id(o.class_name);
  o.position = n.at("position").point3();
  const Node size = n.at("size");
  o.size = size.point3();
  if (!(o.size.x > 0 && o.size.y > 0 && o.size.z > 0)) size.fail("expected 3 positive numbers");
  o.yaw_deg = n.at("yaw_deg").number();
  o.detectability = n.at("detectability").number(0, 1);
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

std::shared_ptr<const Picture> load_picture(const Node& n, const std::string& object_id, const std::string& source,
                                            PictureCache& cache) {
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

Appearance read_appearance(const Node& n, const std::string& object_id, const std::string& source,
                           PictureCache& cache) {
  Appearance a;
  a.image = n.at("image").string();
  const Node facing = n.at("facing");
  const std::string f = facing.string();
  if (f == "camera") a.facing = Appearance::Facing::camera;
  else if (f == "yaw") a.facing = Appearance::Facing::yaw;
  else facing.fail("expected \"camera\" or \"yaw\", got \"" + f + "\"");
  a.picture = load_picture(n.at("image"), object_id, source, cache);
  return a;
}

// Bounds that catch typos (an exposure of 45 for 0.45) while allowing any plausible room.
constexpr double kMaxLightGain = 20, kMaxNoiseSigma = 255;

Lighting read_lighting(const Node& n) {
  Lighting l;
  if (n.has("exposure")) l.exposure = n.at("exposure").positive(kMaxLightGain);
  if (n.has("tint")) {
    const Node tint = n.at("tint");
    tint.numbers(3);  // the shape, then each value's range
    for (int i = 0; i < 3; ++i) l.tint[i] = tint.at(i).number(0, kMaxLightGain);
  }
  if (n.has("spots")) {
    const Node list = n.at("spots");
    for (std::size_t i = 0; i < list.array_size(); ++i) {
      const Node s = list.at(i).object();
      Spot spot;
      spot.position = s.at("position").point2();
      spot.radius_m = s.at("radius_m").positive();
      spot.gain = s.at("gain").number(0, kMaxLightGain);
      l.spots.push_back(spot);
    }
  }
  if (n.has("noise_sigma")) l.noise_sigma = n.at("noise_sigma").number(0, kMaxNoiseSigma);
  return l;
}

CameraModel read_camera(const Node& n) {
  CameraModel c;
  c.width_px = n.at("width_px").positive_integer();
  c.height_px = n.at("height_px").positive_integer();
  c.hfov_deg = n.at("hfov_deg").number(1, 179);
  c.pitch_deg = n.at("pitch_deg").number(-90, 90);
  c.fps = n.at("fps").positive();
  return c;
}

DetectorModel read_detector(const Node& n) {
  DetectorModel d;
  d.rate_hz = n.at("rate_hz").positive();
  d.recall = n.at("recall").number(0, 1);
  d.min_box_px = n.at("min_box_px").number(0, 1e6);
  d.min_visible_fraction = n.at("min_visible_fraction").number(0, 1);
  d.bbox_sigma = n.at("bbox_sigma").number(0, 10);
  const Node conf = n.at("confidence").object();
  d.confidence.mean = conf.at("mean").number(0, 1);
  d.confidence.sigma = conf.at("sigma").number(0, 10);
  d.false_positives_per_frame = n.at("false_positives_per_frame").number(0, 1000);
  if (n.has("confusions")) {
    const Node list = n.at("confusions");
    for (std::size_t i = 0; i < list.array_size(); ++i) {
      const Node c = list.at(i).object();
      d.confusions.push_back({c.at("from").coco_class(), c.at("to").coco_class(), c.at("p").number(0, 1)});
    }
  }
  if (n.has("class_recall")) {
    const Node map = n.at("class_recall").object();
    for (const auto& [name, value] : map.value().items()) {
      const Node entry = map.at(name.c_str());
      if (!coco_class_id(name)) entry.fail("\"" + name + "\" is not a COCO class name");
      d.class_recall[name] = entry.number(0, 1);
    }
  }
  return d;
}

VehicleModel read_vehicle(const Node& n) {
  VehicleModel v;
  v.max_speed_mps = n.at("max_speed_mps").positive();
  v.max_yaw_rate_dps = n.at("max_yaw_rate_dps").positive();
  v.response_time_s = n.at("response_time_s").number(0, 100);
  v.drift_sigma_mps = n.at("drift_sigma_mps").number(0, 100);
  v.radius_m = n.at("radius_m").number(0, 100);
  return v;
}

TeachSpec read_teach(const Node& n) {
  TeachSpec t;
  const Node path = n.at("path");
  for (std::size_t i = 0; i < path.array_size(); ++i) t.path.push_back(path.at(i).point2());
  if (t.path.size() < 2) path.fail("expected at least 2 waypoints");
  t.altitude_m = n.at("altitude_m").positive();
  t.speed_mps = n.at("speed_mps").positive();
  t.corner_radius_m = n.at("corner_radius_m").number(0, 1000);
  return t;
}

RepeatSpec read_repeat(const Node& n) {
  RepeatSpec r;
  r.start_radius_m = n.at("start_radius_m").number(0, 1e6);
  const Node alts = n.at("altitudes_m");
  for (std::size_t i = 0; i < alts.array_size(); ++i) r.altitudes_m.push_back(alts.at(i).positive());
  if (r.altitudes_m.empty()) alts.fail("expected at least one altitude");
  r.random_heading = n.at("random_heading").boolean();
  r.success_radius_m = n.at("success_radius_m").positive();
  r.time_limit_factor = n.at("time_limit_factor").positive();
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
  const Node root = Node(j, source, "").object();
  World w;
  w.source = source;
  w.format = root.at("format").string();
  if (w.format != "semvtr-world/1")
    root.at("format").fail("expected \"semvtr-world/1\", got \"" + w.format + "\"");
  if (root.has("name")) w.name = root.at("name").string();
  if (root.has("description")) w.description = root.at("description").string();
  w.arena = read_arena(root.at("arena").object());
  if (root.has("walls")) {
    const Node walls = root.at("walls");
    for (std::size_t i = 0; i < walls.array_size(); ++i) w.walls.push_back(read_wall(walls.at(i).object(), i));
  }
  const Node objects = root.at("objects");
  std::set<std::string> ids;
  PictureCache pictures;
  for (std::size_t i = 0; i < objects.array_size(); ++i) {
    w.objects.push_back(read_object(objects.at(i).object()));
    if (objects.at(i).has("appearance"))
      w.objects.back().appearance = read_appearance(objects.at(i).at("appearance").object(),
                                                    w.objects.back().id, source, pictures);
    if (!ids.insert(w.objects.back().id).second)
      objects.at(i).at("id").fail("\"" + w.objects.back().id + "\" is not unique");
  }
  w.camera = read_camera(root.at("camera").object());
  w.detector = read_detector(root.at("detector").object());
  w.vehicle = read_vehicle(root.at("vehicle").object());
  w.teach = read_teach(root.at("teach").object());
  w.repeat = read_repeat(root.at("repeat").object());
  if (root.has("render")) {
    const Node render = root.at("render").object();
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
