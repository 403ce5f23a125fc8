#include <catch2/catch.hpp>

#include <random>

#include "detail/assignment.hpp"
#include "detail/one_to_one.hpp"
#include "detail/scene_index.hpp"
#include "semvtr/core/similarity.hpp"
#include "synthetic.hpp"

using namespace semvtr;

TEST_CASE("a score column holds every keyframe's exact scene score over the floor", "[matcher]") {
  // Three classes: many keyframes where two current objects want the same taught one.
  const auto corridor = test::make_corridor(600, 31, 3);
  const Route route = corridor.teach(600);
  const SimilarityConfig similarity;
  const detail::SceneIndex index(route, similarity, 0.1);
  std::mt19937_64 rng(6);
  for (double s : {12.0, 250.5, 590.0}) {
    const Scene scene = corridor.observe(s, rng, 3.0, 0.9);
    const detail::SparseColumn col = index.score(scene, 0, 600);
    std::vector<std::int32_t> keyframes;
    std::vector<float> scores;
    for (int k = 0; k < 600; ++k) {
      const float v = scene_similarity(scene, route.keyframes[static_cast<std::size_t>(k)].scene, similarity);
      if (v >= 0.1f) keyframes.push_back(k), scores.push_back(v);
    }
    CHECK(col.index == keyframes);
    CHECK(col.score == scores);
  }
}

TEST_CASE("matching class by class scores as one assignment over all objects", "[similarity]") {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<float> u(0, 1);
  const auto scene = [&](int n) {
    Scene s;
    for (int i = 0; i < n; ++i) {
      const float x = 300 * u(rng), y = 200 * u(rng), w = 10 + 60 * u(rng), h = 10 + 60 * u(rng);
      s.objects.push_back({static_cast<int>(rng() % 3), "c", {x, y, x + w, y + h}, 0.9f});
    }
    return s;
  };
  detail::OneToOne m;
  for (int t = 0; t < 500; ++t) {
    const Scene a = scene(static_cast<int>(rng() % 9)), b = scene(static_cast<int>(rng() % 9));
    const int rows = static_cast<int>(a.objects.size()), cols = static_cast<int>(b.objects.size());
    std::vector<float> w(static_cast<std::size_t>(rows * cols));
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        w[static_cast<std::size_t>(r * cols + c)] =
            object_similarity(a.objects[static_cast<std::size_t>(r)], b.objects[static_cast<std::size_t>(c)], 3.0f);
    float sum = 0;
    const auto assign = detail::max_weight_assignment(w, rows, cols);
    for (int r = 0; r < rows; ++r)
      if (assign[static_cast<std::size_t>(r)] >= 0)
        sum += w[static_cast<std::size_t>(r * cols + assign[static_cast<std::size_t>(r)])];
    const float reference = rows + cols == 0 ? 0.0f : sum / static_cast<float>(std::max(rows, cols));
    CHECK(detail::match_one_to_one(a, b, 3.0f, m) == Approx(reference).epsilon(1e-6));
  }
}
