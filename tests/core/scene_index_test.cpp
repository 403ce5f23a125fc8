#include <catch2/catch.hpp>

#include <random>
#include <span>
#include <stdexcept>
#include <tuple>

#include "detail/assignment.hpp"
#include "detail/one_to_one.hpp"
#include "detail/scene_index.hpp"
#include "semvtr/core/similarity.hpp"
#include "synthetic.hpp"

using namespace semvtr;

namespace {

// The column scene_similarity gives over keyframes [lo, hi): the reference, cell by cell.
detail::SparseColumn exact_column(const Scene& scene, const Route& route, int lo, int hi,
                                  const SimilarityConfig& similarity) {
  detail::SparseColumn col;
  for (int k = lo; k < hi; ++k) {
    const float v = scene_similarity(scene, route.keyframes[static_cast<std::size_t>(k)].scene, similarity);
    if (v >= 0.1f) col.index.push_back(k), col.score.push_back(v);
  }
  return col;
}

}  // namespace

TEST_CASE("a score column holds every keyframe's exact scene score over the floor", "[matcher]") {
  // Three classes: many keyframes where two current objects want the same taught one. The
  // whole route, and ranges of 1 to 12 keyframes around the place seen (read keyframe by
  // keyframe, as an experience's probe is).
  const auto corridor = test::make_corridor(600, 31, 3);
  const Route route = corridor.teach(600);
  const SimilarityConfig similarity;
  const detail::SceneIndex index(route, similarity, 0.1);
  std::mt19937_64 rng(6);
  int short_cells = 0;
  for (double s : {12.0, 250.5, 590.0}) {
    const Scene scene = corridor.observe(s, rng, 3.0, 0.9);
    for (int length = 1; length <= 13; ++length) {
      const int lo = length == 13 ? 0 : static_cast<int>(s) - length / 2, hi = length == 13 ? 600 : lo + length;
      const detail::SparseColumn col = index.score(scene, lo, hi);
      const detail::SparseColumn exact = exact_column(scene, route, lo, hi, similarity);
      CHECK(col.index == exact.index);
      CHECK(col.score == exact.score);
      if (length < 13) short_cells += static_cast<int>(exact.index.size());
    }
  }
  CHECK(short_cells > 20);
}

TEST_CASE("an object of no class counts but pairs with nothing, in a short range as in a long one", "[matcher]") {
  // 14 keyframes, every other one of 40 chairs (taught objects past the 32 the rows keep a bit
  // for), the others a chair and an object of no class (-1); two views, each with an unknown
  // object too. The index scores them as scene_similarity scores the same scenes with each
  // unknown object of a class of its own, keyframe by keyframe (ranges of 1) as over the whole
  // route (the postings).
  const auto box = [](float x) { return Box{x, 100, x + 40, 180}; };
  const auto chairs = [&](float shift) {
    Scene s;
    for (int j = 0; j < 40; ++j) s.objects.push_back({56, "chair", box(20.0f * j + shift), 0.9f});
    return s;
  };
  const auto scenes = [&](int taught_unknown, int seen_unknown) {
    Scene few, near_few = chairs(0), near_many = chairs(3);
    few.objects = {{taught_unknown, "", box(100), 0.9f}, {56, "chair", box(300), 0.9f}};
    near_few.objects = {
        {seen_unknown, "", box(100), 0.9f}, {56, "chair", box(305), 0.9f}, {56, "chair", box(700), 0.9f}};
    near_many.objects.push_back({seen_unknown, "", box(100), 0.9f});
    Route route;
    for (int k = 0; k < 14; ++k) route.keyframes.push_back(test::keyframe(k % 2 ? few : chairs(0), 0.2 * k));
    return std::tuple{route, near_few, near_many};
  };
  const auto [route, near_few, near_many] = scenes(-1, -1);
  const auto [reference, near_few_reference, near_many_reference] = scenes(70, 71);  // classes that meet nothing
  const SimilarityConfig similarity;
  const detail::SceneIndex index(route, similarity, 0.1);
  for (auto [seen, seen_reference, kept] :
       {std::tuple{near_few, near_few_reference, std::vector<std::int32_t>{1, 3, 5, 7, 9, 11, 13}},
        std::tuple{near_many, near_many_reference, std::vector<std::int32_t>{0, 2, 4, 6, 8, 10, 12}}}) {
    const detail::SparseColumn exact = exact_column(seen_reference, reference, 0, 14, similarity);
    REQUIRE(exact.index == kept);  // the others under the floor
    const detail::SparseColumn whole = index.score(seen, 0, 14);
    CHECK(whole.index == exact.index);
    CHECK(whole.score == exact.score);
    std::vector<float> one_by_one;
    for (int k = 0; k < 14; ++k)
      for (float v : index.score(seen, k, k + 1).score) one_by_one.push_back(v);
    CHECK(one_by_one == exact.score);
  }
}

TEST_CASE("a keyframe of more than 255 objects scores exactly, its later objects in conflict", "[matcher]") {
  // The postings keep an object's index in 8 bits: from the 256th on all share one. Two rows of
  // 150 chairs and cups, each chair wanted by two seen chairs (a conflict: the assignment), and
  // the best match of one seen cup the 290th object: the cells are scene_similarity's.
  Scene many;
  for (int j = 0; j < 300; ++j)
    many.objects.push_back({j % 2 ? 41 : 56, j % 2 ? "cup" : "chair",
                            Box{10.0f * (j / 2), j % 2 ? 200.0f : 100.0f, 10.0f * (j / 2) + 8, j % 2 ? 240.0f : 140.0f},
                            0.9f});
  Scene seen;
  for (int j : {0, 0, 288, 289}) {
    const Box b = many.objects[static_cast<std::size_t>(j)].box;
    seen.objects.push_back(
        {many.objects[static_cast<std::size_t>(j)].class_id, "", Box{b.x1 + 1, b.y1, b.x2 + 1, b.y2}, 0.9f});
  }
  Route route;
  for (int k = 0; k < 3; ++k) route.keyframes.push_back(test::keyframe(k == 1 ? many : seen, 0.2 * k));
  const SimilarityConfig similarity;
  const detail::SceneIndex index(route, similarity, 0.01);
  for (auto [lo, hi] : {std::pair{0, 3}, std::pair{1, 2}}) {  // the postings and keyframe by keyframe
    const detail::SparseColumn col = index.score(seen, lo, hi);
    detail::SparseColumn exact;
    for (int k = lo; k < hi; ++k) {
      const float v = scene_similarity(seen, route.keyframes[static_cast<std::size_t>(k)].scene, similarity);
      if (v >= 0.01f) exact.index.push_back(k), exact.score.push_back(v);
    }
    REQUIRE(exact.index.size() == static_cast<std::size_t>(hi - lo));
    CHECK(col.index == exact.index);
    CHECK(col.score == exact.score);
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

TEST_CASE(
    "a layered index scores a range of one layer as that layer's own index does, numbered after the layers before it",
    "[matcher]") {
  // Two layers of one corridor seen differently: ranges in both, and one running across the
  // boundary, give each layer's own cells, layer 1's keyframe k numbered 300 + k.
  const auto corridor = test::make_corridor(300, 31, 3);
  const Route teach = corridor.teach(300);
  std::mt19937_64 rng(8);
  Route seen;
  for (int k = 0; k < 300; ++k) seen.keyframes.push_back(test::keyframe(corridor.observe(k, rng, 3.0, 0.9), k * 0.2));
  const SimilarityConfig similarity;
  const detail::SceneIndex alone0(teach, similarity, 0.1), alone1(seen, similarity, 0.1);
  const detail::SceneIndex layered({teach.keyframes, seen.keyframes}, similarity, 0.1);
  CHECK(layered.size() == 600);
  const Scene scene = corridor.observe(150.5, rng, 3.0, 0.9);
  const std::vector<std::pair<int, int>> ranges{{100, 200}, {280, 320}, {400, 500}};
  const detail::SparseColumn col = layered.score(scene, ranges, std::nullopt, 0);
  std::vector<std::int32_t> index;
  std::vector<float> score;
  for (auto [lo, hi, alone, base] : {std::tuple{100, 200, &alone0, 0}, std::tuple{280, 300, &alone0, 0},
                                     std::tuple{0, 20, &alone1, 300}, std::tuple{100, 200, &alone1, 300}}) {
    const detail::SparseColumn part = alone->score(scene, lo, hi);
    for (std::size_t j = 0; j < part.index.size(); ++j)
      index.push_back(base + part.index[j]), score.push_back(part.score[j]);
  }
  REQUIRE(!index.empty());
  CHECK(col.index == index);
  CHECK(col.score == score);
  CHECK(col.lo == 100);
  CHECK(col.hi == 500);
}

TEST_CASE("layers of different lengths are refused", "[matcher]") {
  const Route teach = test::make_corridor(30, 31, 3).teach(30);
  const std::span<const Keyframe> shorter(teach.keyframes.data(), 29);
  CHECK_THROWS_AS(detail::SceneIndex({teach.keyframes, shorter}, SimilarityConfig{}, 0.1), std::invalid_argument);
}
