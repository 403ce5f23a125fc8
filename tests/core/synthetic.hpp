#pragma once
// A synthetic corridor for matcher and mission tests: landmarks along a line, seen by a camera
// that looks down the corridor from position s (in keyframe units).

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "keyframes.hpp"
#include "semvtr/core/coco.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr::test {

struct Landmark {
  int class_id;
  double position;  // along the corridor, keyframe units
  double lateral;   // metres-like units, left negative
  double size;
};

struct Corridor {
  std::vector<Landmark> landmarks;
  CameraSize camera{856, 480};
  double view = 12.0;  // how far ahead landmarks are seen

  // What the camera sees at s; noise in pixels on each box edge, recall in 0..1.
  Scene observe(double s, std::mt19937_64& rng, double noise_px = 0, double recall = 1) const {
    Scene scene;
    std::normal_distribution<double> n(0, 1);
    std::uniform_real_distribution<double> u(0, 1);
    const double f = 400;
    // Landmarks are sorted by position (see sort()): only those in view are visited.
    auto first = std::lower_bound(landmarks.begin(), landmarks.end(), s + 0.5,
                                  [](const Landmark& l, double p) { return l.position < p; });
    for (auto it = first; it != landmarks.end() && it->position <= s + view; ++it) {
      const Landmark& l = *it;
      const double d = l.position - s;
      if (d < 0.5 || d > view) continue;
      if (recall < 1 && u(rng) > recall) continue;
      const double cx = camera.width_px / 2.0 + f * l.lateral / d;
      const double w = f * l.size / d;
      const double cy = camera.height_px / 2.0 + f * 0.5 / d;
      Box b{float(cx - w / 2 + noise_px * n(rng)), float(cy - w / 2 + noise_px * n(rng)),
            float(cx + w / 2 + noise_px * n(rng)), float(cy + w / 2 + noise_px * n(rng))};
      if (b.x2 < 0 || b.x1 > camera.width_px) continue;
      scene.objects.push_back({l.class_id, std::string(coco_class_name(l.class_id)), b, 0.9f});
    }
    return scene;
  }

  void sort() {
    std::sort(landmarks.begin(), landmarks.end(),
              [](const Landmark& a, const Landmark& b) { return a.position < b.position; });
  }

  Route teach(int keyframes, double step = 1.0) const {
    Route r;
    r.name = "corridor";
    r.camera = camera;
    std::mt19937_64 rng(1);
    for (int i = 0; i < keyframes; ++i) r.keyframes.push_back(keyframe(observe(i * step, rng), i * 0.2));
    return r;
  }
};

// Landmarks every ~1.5 keyframes with random classes from `classes` distinct ones.
inline Corridor make_corridor(int length, std::uint64_t seed, int classes = 20) {
  Corridor c;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> cls(0, classes - 1);
  std::uniform_real_distribution<double> lat(-2.0, 2.0), size(0.3, 1.0), gap(0.8, 2.2);
  for (double p = 0; p < length + c.view; p += gap(rng)) c.landmarks.push_back({cls(rng) + 24, p, lat(rng), size(rng)});
  return c;
}

}  // namespace semvtr::test
