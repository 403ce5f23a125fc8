#include "detail/picture_render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "detail/picture.hpp"
#include "detail/random.hpp"
#include "semvtr/core/angles.hpp"

namespace semvtr::detail {
namespace {

constexpr double kMinArea_px2 = 1;  // a picture projecting smaller than this (edge-on) is not drawn

Point3 add(const Point3& a, const Point3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Point3 minus(const Point3& a, const Point3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }

// The picture's rectangle in the world: its top-left corner and the vectors along its full width
// (left to right as seen from its front) and full height (downwards).
struct Quad {
  Point3 top_left, across, down;
};

Quad picture_quad(const WorldObject& o, const Picture& picture, const Point3& eye) {
  const double scale = std::min(o.size.x / picture.width(), o.size.z / picture.height());
  const double w = scale * picture.width(), h = scale * picture.height();
  double rx = std::cos(o.yaw_deg * kRadiansPerDegree), ry = std::sin(o.yaw_deg * kRadiansPerDegree);
  const double dx = o.position.x - eye.x, dy = o.position.y - eye.y, d = std::hypot(dx, dy);
  if (o.appearance->facing == Appearance::Facing::camera && d > 1e-9) rx = dy / d, ry = -dx / d;  // the eye's right
  return {
      {o.position.x - 0.5 * w * rx, o.position.y - 0.5 * w * ry, o.position.z + h}, {w * rx, w * ry, 0}, {0, 0, -h}};
}

double area(const std::vector<cv::Point2f>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& q = p[(i + 1) % p.size()];
    a += p[i].x * q.y - q.x * p[i].y;
  }
  return 0.5 * std::abs(a);
}

// Image pixel (continuous) of level pixel (continuous): K [across/cols | down/rows | top_left] in
// the optical frame, then shifted to pixel indices (centres at +0.5) inside `roi`.
cv::Matx33d level_to_roi(const PinholeCamera& camera, const Quad& q, const cv::Mat& level, const cv::Rect& roi) {
  const Point3 o = camera.to_camera(q.top_left);
  const Point3 zero = camera.to_camera(camera.eye());
  const Point3 a = minus(camera.to_camera(add(camera.eye(), q.across)), zero);
  const Point3 b = minus(camera.to_camera(add(camera.eye(), q.down)), zero);
  const double f = camera.focal_px();
  const Point2 c = camera.principal_point();
  const cv::Matx33d K(f, 0, c.x, 0, f, c.y, 0, 0, 1);
  const cv::Matx33d plane(a.x / level.cols, b.x / level.rows, o.x, a.y / level.cols, b.y / level.rows, o.y,
                          a.z / level.cols, b.z / level.rows, o.z);
  const cv::Matx33d from_index(1, 0, 0.5, 0, 1, 0.5, 0, 0, 1);
  const cv::Matx33d to_index(1, 0, -0.5 - roi.x, 0, 1, -0.5 - roi.y, 0, 0, 1);
  return to_index * K * plane * from_index;
}

// image = picture * gain + image * (1 - alpha), the picture premultiplied.
void blend(cv::Mat& image, const cv::Mat& picture, double gain) {
  const int g = static_cast<int>(std::lround(gain * 256));
  for (int r = 0; r < picture.rows; ++r) {
    const auto* s = picture.ptr<cv::Vec4b>(r);
    auto* d = image.ptr<cv::Vec3b>(r);
    for (int c = 0; c < picture.cols; ++c) {
      const int a = s[c][3];
      if (a == 0) continue;
      for (int k = 0; k < 3; ++k)
        d[c][k] = static_cast<uchar>(std::min(255, ((s[c][k] * g) >> 8) + (d[c][k] * (255 - a) + 127) / 255));
    }
  }
}

}  // namespace

double spot_gain(const std::vector<Spot>& spots, const Point2& at) {
  double gain = 1;
  for (const auto& s : spots) {
    const double t = std::hypot(at.x - s.position.x, at.y - s.position.y) / s.radius_m;
    if (t < 1) gain *= 1 + (s.gain - 1) * 0.5 * (1 + std::cos(std::numbers::pi * t));
  }
  return gain;
}

void draw_picture(cv::Mat& image, const PinholeCamera& camera, const WorldObject& object, double gain) {
  const Picture& picture = *object.appearance->picture;
  const Quad q = picture_quad(object, picture, camera.eye());
  std::vector<Point3> corners;
  for (const Point3& p :
       {q.top_left, add(q.top_left, q.across), add(add(q.top_left, q.across), q.down), add(q.top_left, q.down)})
    corners.push_back(camera.to_camera(p));
  const auto clipped = clip_near(corners, kPictureNear_m);
  if (clipped.size() < 3) return;
  std::vector<cv::Point2f> px;
  for (const auto& c : clipped) {
    const Point2 p = camera.project(c);
    px.emplace_back(static_cast<float>(std::clamp(p.x, -1e5, 1e5)), static_cast<float>(std::clamp(p.y, -1e5, 1e5)));
  }
  if (area(px) < kMinArea_px2) return;
  const cv::Rect bounds = cv::boundingRect(px);
  const cv::Rect roi = bounds & cv::Rect(0, 0, image.cols, image.rows);
  if (roi.empty()) return;
  // Mip level by the drawn size of the whole picture (its unclipped edge lengths).
  const auto edge = [&](int i, int j) {
    const Point2 a = camera.project(corners[i]), b = camera.project(corners[j]);
    return std::hypot(a.x - b.x, a.y - b.y);
  };
  const bool whole = std::all_of(corners.begin(), corners.end(), [](const Point3& c) { return c.z >= kPictureNear_m; });
  const cv::Mat& level = whole ? picture.level_for(std::max(edge(0, 1), edge(3, 2)), std::max(edge(0, 3), edge(1, 2)))
                               : picture.level_for(1e9, 1e9);
  cv::Mat patch;
  cv::warpPerspective(level, patch, level_to_roi(camera, q, level, roi), roi.size(), cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar::all(0));
  if (!whole) {  // rays meeting the picture's plane behind the camera must not show it
    cv::Mat inside(roi.size(), CV_8U, cv::Scalar(0));
    std::vector<cv::Point> poly;
    for (const auto& p : px) poly.emplace_back(cvRound((p.x - roi.x) * 16), cvRound((p.y - roi.y) * 16));
    cv::fillConvexPoly(inside, poly, cv::Scalar(255), cv::LINE_8, 4);
    patch.setTo(cv::Scalar::all(0), inside == 0);
  }
  cv::Mat target = image(roi);
  blend(target, patch, gain);
}

void light_floor(cv::Mat& image, const PinholeCamera& camera, const Arena& arena, const std::vector<Spot>& spots) {
  constexpr int kStep = 8;
  cv::Mat grid((image.rows + kStep - 1) / kStep, (image.cols + kStep - 1) / kStep, CV_32F);
  const Point3 eye = camera.eye();
  for (int i = 0; i < grid.rows; ++i)
    for (int j = 0; j < grid.cols; ++j) {
      const Point3 d = camera.ray_to_world({(j + 0.5) * kStep, (i + 0.5) * kStep});
      float g = 1;
      if (d.z < -1e-9) {
        const double t = -eye.z / d.z;
        const Point2 floor{eye.x + t * d.x, eye.y + t * d.y};
        if (floor.x >= arena.min.x && floor.x <= arena.max.x && floor.y >= arena.min.y && floor.y <= arena.max.y)
          g = static_cast<float>(spot_gain(spots, floor));
      }
      grid.at<float>(i, j) = g;
    }
  // Only the grid cells a spot reaches (and their neighbours, for the interpolation) change pixels.
  cv::Mat lit = grid != 1.0f;
  if (cv::countNonZero(lit) == 0) return;
  const cv::Rect cells =
      (cv::boundingRect(lit) + cv::Point(-1, -1) + cv::Size(2, 2)) & cv::Rect(0, 0, grid.cols, grid.rows);
  cv::Mat gain;
  cv::resize(grid, gain, cv::Size(grid.cols * kStep, grid.rows * kStep), 0, 0, cv::INTER_LINEAR);
  const cv::Rect area = cv::Rect(cells.x * kStep, cells.y * kStep, cells.width * kStep, cells.height * kStep) &
                        cv::Rect(0, 0, image.cols, image.rows);
  for (int r = area.y; r < area.br().y; ++r) {
    const float* g = gain.ptr<float>(r);
    auto* p = image.ptr<cv::Vec3b>(r);
    for (int c = area.x; c < area.br().x; ++c)
      if (g[c] != 1.0f)
        p[c] = cv::Vec3b(cv::saturate_cast<uchar>(p[c][0] * g[c]), cv::saturate_cast<uchar>(p[c][1] * g[c]),
                         cv::saturate_cast<uchar>(p[c][2] * g[c]));
  }
}

NoiseBank::NoiseBank(cv::Size frame, double sigma, std::uint64_t seed)
    : up(frame.height + kNoiseMargin_px, frame.width + kNoiseMargin_px, CV_8UC3), down(up.size(), CV_8UC3) {
  std::mt19937_64 rng(seed ^ 0x6e6f697365ull);  // "noise": not the simulator's generator
  const auto store = [&](uchar* u, uchar* d, double x) {
    const long v = std::lround(sigma * x);
    *u = static_cast<uchar>(std::clamp(v, 0L, 255L));
    *d = static_cast<uchar>(std::clamp(-v, 0L, 255L));
  };
  for (int r = 0; r < up.rows; ++r) {
    uchar *u = up.ptr<uchar>(r), *d = down.ptr<uchar>(r);
    for (int i = 0, n = 3 * up.cols; i < n; i += 2) {  // Box-Muller, both values of a pair
      const double radius = std::sqrt(-2.0 * std::log(1.0 - uniform01(rng))),
                   angle = 2 * std::numbers::pi * uniform01(rng);
      store(u + i, d + i, radius * std::cos(angle));
      if (i + 1 < n) store(u + i + 1, d + i + 1, radius * std::sin(angle));
    }
  }
}

void apply_light(cv::Mat& image, const Lighting& light, const NoiseBank* noise, std::uint64_t frame_key) {
  const cv::Scalar bgr(light.exposure * light.tint[2], light.exposure * light.tint[1], light.exposure * light.tint[0]);
  if (bgr != cv::Scalar(1, 1, 1)) cv::multiply(image, bgr, image);
  if (!noise) return;
  const int dx = static_cast<int>(frame_key % static_cast<std::uint64_t>(noise->up.cols - image.cols + 1));
  const int dy = static_cast<int>((frame_key >> 32) % static_cast<std::uint64_t>(noise->up.rows - image.rows + 1));
  const cv::Rect window(dx, dy, image.cols, image.rows);
  // One of up, down is 0 at each element, so the two saturating steps equal one saturated sum.
  cv::add(image, noise->up(window), image);
  cv::subtract(image, noise->down(window), image);
}

}  // namespace semvtr::detail
