// The simulator's camera picture: flat-shaded polygons drawn far to near (painter's algorithm),
// for people watching; in worlds with pictures, the objects' pictures and light, for a real CNN.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "detail/geometry.hpp"
#include "detail/picture_render.hpp"
#include "semvtr/core/angles.hpp"
#include "semvtr/drone/simulator.hpp"

namespace semvtr {
namespace {

constexpr double kNear_m = 0.05;  // polygons are clipped to this depth before projection
constexpr int kShift = 4;         // fixed-point bits of polygon vertices (sub-pixel edges)
const cv::Scalar kBackground(40, 40, 40), kFloor(112, 120, 126), kFloorGrid(92, 98, 104);
const cv::Scalar kCeiling(215, 215, 210), kRoomWall(188, 196, 202), kWall(150, 165, 185);

struct Vec {
  double x, y, z;
};
double dot(const Vec& a, const Vec& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec sub(const Point3& a, const Point3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }

// Brightness of a face with outward normal n under a fixed light from above and south-west.
double shade(const Vec& n) {
  const Vec light{0.35, 0.45, 0.82};
  return 0.55 + 0.45 * std::max(0.0, dot(n, light));
}
cv::Scalar scaled(const cv::Scalar& c, double k) { return {c[0] * k, c[1] * k, c[2] * k}; }

cv::Scalar class_colour(int class_id) {
  return {60.0 + (class_id * 53) % 170, 60.0 + (class_id * 97) % 170, 60.0 + (class_id * 29) % 170};
}

class Painter {
 public:
  Painter(const detail::PinholeCamera& camera, cv::Mat& image) : camera_(camera), image_(image) {}

  // Fills a convex planar polygon given in world coordinates.
  void polygon(const std::vector<Point3>& world, const cv::Scalar& colour, bool outline = false) {
    std::vector<Point3> cam;
    for (const auto& p : world) cam.push_back(camera_.to_camera(p));
    const auto clipped = detail::clip_near(cam, kNear_m);
    if (clipped.size() < 3) return;
    std::vector<cv::Point> px;
    for (const auto& c : clipped) px.push_back(fixed(camera_.project(c)));
    cv::fillConvexPoly(image_, px, colour, cv::LINE_8, kShift);
    if (outline) cv::polylines(image_, px, true, scaled(colour, 0.6), 1, cv::LINE_8, kShift);
  }

  void line(const Point3& a, const Point3& b, const cv::Scalar& colour) {
    Point3 ca = camera_.to_camera(a), cb = camera_.to_camera(b);
    if (ca.z < kNear_m && cb.z < kNear_m) return;
    if (ca.z < kNear_m) ca = detail::at_near(cb, ca, kNear_m);
    if (cb.z < kNear_m) cb = detail::at_near(ca, cb, kNear_m);
    cv::line(image_, fixed(camera_.project(ca)), fixed(camera_.project(cb)), colour, 1, cv::LINE_8, kShift);
  }

 private:
  static cv::Point fixed(const Point2& p) {
    // Far-off vertices are clamped so that fixed-point coordinates cannot overflow.
    const double k = 1 << kShift, lim = 1e5;
    return {static_cast<int>(std::lround(std::clamp(p.x, -lim, lim) * k)),
            static_cast<int>(std::lround(std::clamp(p.y, -lim, lim) * k))};
  }

  const detail::PinholeCamera& camera_;
  cv::Mat& image_;
};

void draw_room(Painter& paint, const World& world) {
  const auto& a = world.arena;
  const double top = a.ceiling_m;
  const std::array<Point2, 4> c{a.min, Point2{a.max.x, a.min.y}, a.max, Point2{a.min.x, a.max.y}};
  std::vector<Point3> floor, ceiling;
  for (const auto& p : c) floor.push_back({p.x, p.y, 0}), ceiling.push_back({p.x, p.y, top});
  paint.polygon(floor, kFloor);
  paint.polygon(ceiling, kCeiling);
  for (double x = std::ceil(a.min.x); x <= a.max.x; x += 1) paint.line({x, a.min.y, 0}, {x, a.max.y, 0}, kFloorGrid);
  for (double y = std::ceil(a.min.y); y <= a.max.y; y += 1) paint.line({a.min.x, y, 0}, {a.max.x, y, 0}, kFloorGrid);
  for (std::size_t i = 0; i < 4; ++i) {
    const Point2 p = c[i], q = c[(i + 1) % 4];
    const double len = std::hypot(q.x - p.x, q.y - p.y);
    const Vec inward{-(q.y - p.y) / len, (q.x - p.x) / len, 0};  // corners run counter-clockwise
    paint.polygon({{p.x, p.y, 0}, {q.x, q.y, 0}, {q.x, q.y, top}, {p.x, p.y, top}}, scaled(kRoomWall, shade(inward)));
  }
}

void draw_wall(Painter& paint, const Wall& w, const Point3& eye) {
  const double len = std::hypot(w.to.x - w.from.x, w.to.y - w.from.y);
  Vec n{-(w.to.y - w.from.y) / len, (w.to.x - w.from.x) / len, 0};
  if (dot(n, sub(eye, {w.from.x, w.from.y, 0})) < 0) n = {-n.x, -n.y, 0};  // the side we see
  paint.polygon(
      {{w.from.x, w.from.y, 0}, {w.to.x, w.to.y, 0}, {w.to.x, w.to.y, w.height_m}, {w.from.x, w.from.y, w.height_m}},
      scaled(kWall, shade(n)), true);
}

void draw_object(Painter& paint, cv::Mat& image, const detail::PinholeCamera& camera, const WorldObject& o,
                 bool with_name) {
  const double c = std::cos(deg_to_rad(o.yaw_deg)), s = std::sin(deg_to_rad(o.yaw_deg));
  const auto corner = [&](int i, int j, int k) { return detail::box_point(o, i, j, k); };
  struct Face {
    std::array<int, 12> ijk;  // four corners, (i, j, k) each
    Vec normal;
  };
  const std::array<Face, 6> faces{{
      {{0, 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1}, {-c, -s, 0}},
      {{1, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1}, {c, s, 0}},
      {{0, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0, 1}, {s, -c, 0}},
      {{0, 1, 0, 1, 1, 0, 1, 1, 1, 0, 1, 1}, {-s, c, 0}},
      {{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, {0, 0, -1}},
      {{0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1}, {0, 0, 1}},
  }};
  const cv::Scalar colour = class_colour(o.class_id);
  for (const auto& f : faces) {
    std::vector<Point3> poly;
    for (int v = 0; v < 4; ++v) poly.push_back(corner(f.ijk[3 * v], f.ijk[3 * v + 1], f.ijk[3 * v + 2]));
    if (dot(f.normal, sub(camera.eye(), poly[0])) <= 0) continue;  // faces away
    paint.polygon(poly, scaled(colour, shade(f.normal)), true);
  }
  if (!with_name) return;
  // The class name above the box's projection.
  double u = 1e9, v = 1e9, u2 = -1e9;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) {
        const Point3 p = camera.to_camera(corner(i, j, k));
        if (p.z < kNear_m) return;
        const Point2 px = camera.project(p);
        u = std::min(u, px.x), v = std::min(v, px.y), u2 = std::max(u2, px.x);
      }
  if (u2 < 0 || u > image.cols || v > image.rows) return;
  const cv::Point at(static_cast<int>(std::clamp(u, 0.0, image.cols - 40.0)),
                     static_cast<int>(std::clamp(v - 4, 12.0, double(image.rows))));
  cv::putText(image, o.class_name, at, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(image, o.class_name, at, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

double distance(const Point3& eye, double x, double y) { return std::hypot(x - eye.x, y - eye.y); }

// A key per seed and simulated time for the sensor noise (splitmix64 of both).
std::uint64_t frame_key(std::uint64_t seed, double time_s) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ull * (1 + static_cast<std::uint64_t>(std::llround(time_s * 1e6)));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

}  // namespace

cv::Mat Simulator::render() const {
  cv::Mat image(world_.camera.height_px, world_.camera.width_px, CV_8UC3, kBackground);
  const detail::PinholeCamera camera(world_.camera, pose_);
  const Point3 eye = camera.eye();
  Painter paint(camera, image);
  draw_room(paint, world_);
  const bool pictures = world_.has_pictures();
  const Lighting* light = world_.render.lighting ? &*world_.render.lighting : nullptr;
  if (light && !light->spots.empty()) detail::light_floor(image, camera, world_.arena, light->spots);
  const auto draw = [&](const WorldObject& o) {
    if (o.appearance && o.appearance->picture)
      detail::draw_picture(image, camera, o, light ? detail::spot_gain(light->spots, {o.position.x, o.position.y}) : 1);
    else
      draw_object(paint, image, camera, o, !pictures);  // no text a CNN could read in picture worlds
  };

  // Objects behind a wall first, then the walls, then the rest; far to near within each.
  std::vector<const WorldObject*> behind, in_front;
  for (const auto& o : world_.objects) {
    bool hidden = false;
    for (int i = 0; i < 8 && !hidden; ++i)
      for (const auto& w : world_.walls)
        hidden = hidden || detail::wall_hides(w, eye, detail::box_point(o, i & 1, (i >> 1) & 1, (i >> 2) & 1));
    (hidden ? behind : in_front).push_back(&o);
  }
  const auto farther = [&](const WorldObject* a, const WorldObject* b) {
    return distance(eye, a->position.x, a->position.y) > distance(eye, b->position.x, b->position.y);
  };
  std::sort(behind.begin(), behind.end(), farther);
  std::sort(in_front.begin(), in_front.end(), farther);
  std::vector<const Wall*> walls;
  for (const auto& w : world_.walls) walls.push_back(&w);
  std::sort(walls.begin(), walls.end(), [&](const Wall* a, const Wall* b) {
    return distance(eye, 0.5 * (a->from.x + a->to.x), 0.5 * (a->from.y + a->to.y)) >
           distance(eye, 0.5 * (b->from.x + b->to.x), 0.5 * (b->from.y + b->to.y));
  });

  for (const auto* o : behind) draw(*o);
  for (const auto* w : walls) draw_wall(paint, *w, eye);
  for (const auto* o : in_front) draw(*o);
  if (light) detail::apply_light(image, *light, noise_.get(), frame_key(seed_, time_s_));
  return image;
}

}  // namespace semvtr
