#include "detail/scene_index.hpp"

#include <algorithm>
#include <bit>
#include <limits>
#include <stdexcept>

#include "detail/one_to_one.hpp"

namespace semvtr::detail {

float SparseColumn::at(int k) const {
  auto it = std::lower_bound(index.begin(), index.end(), k);
  if (it == index.end() || *it != k) return 0.0f;
  return score[static_cast<std::size_t>(it - index.begin())];
}

int SparseColumn::experience_at(int k) const {
  if (source.empty()) return -1;
  auto it = std::lower_bound(index.begin(), index.end(), k);
  if (it == index.end() || *it != k) return -1;
  return source[static_cast<std::size_t>(it - index.begin())] - 1;
}

SceneIndex::SceneIndex(const Route& route, SimilarityConfig similarity, double floor)
    : SceneIndex(std::vector<std::span<const Keyframe>>{route.keyframes}, similarity, floor) {}

SceneIndex::SceneIndex(std::vector<std::span<const Keyframe>> layers, SimilarityConfig similarity, double floor)
    : similarity_(similarity), floor_(static_cast<float>(floor)) {
  per_layer_ = layers.empty() ? 0 : static_cast<int>(layers.front().size());
  if (per_layer_ >= (1 << 24))
    throw std::invalid_argument("a scene index's layers can hold at most 16777215 keyframes");
  keyframes_ = per_layer_ * static_cast<int>(layers.size());
  layers_.reserve(layers.size());
  headings_.reserve(static_cast<std::size_t>(keyframes_));
  for (std::span<const Keyframe> keyframes : layers) {
    if (static_cast<int>(keyframes.size()) != per_layer_)
      throw std::invalid_argument("a scene index's layers need as many keyframes each");
    layers_.emplace_back().keyframes = keyframes;
    for (const Keyframe& k : keyframes) {
      headings_.push_back(k.heading_rad);
      for (const auto& o : k.scene.objects) classes_ = std::max(classes_, o.class_id + 1);
    }
  }
  // After every layer's postings, in one allocation: the postings stay as close together as
  // without them (measured: interleaved, reading every layer everywhere took 4 % longer).
  for (Layer& layer : layers_) add_postings(layer);
  for (Layer& layer : layers_) add_objects(layer);
  rows_.resize(static_cast<std::size_t>(per_layer_));
  touched_.assign(static_cast<std::size_t>(per_layer_ / 64 + 1), 0);
}

// The layer's postings, class after class, at the end of postings_ (reserved by the first call).
void SceneIndex::add_postings(Layer& layer) {
  if (postings_.capacity() == 0) {
    std::size_t total = 0;
    for (const Layer& l : layers_)
      for (const Keyframe& k : l.keyframes) total += k.scene.objects.size();
    postings_.reserve(total);
  }
  layer.class_start.assign(static_cast<std::size_t>(classes_) + 1, 0);
  for (const Keyframe& k : layer.keyframes)
    for (const auto& o : k.scene.objects)
      if (o.class_id >= 0) ++layer.class_start[static_cast<std::size_t>(o.class_id) + 1];
  layer.class_start[0] = static_cast<std::uint32_t>(postings_.size());
  for (std::size_t c = 0; c < static_cast<std::size_t>(classes_); ++c) layer.class_start[c + 1] += layer.class_start[c];
  postings_.resize(layer.class_start.back());
  std::vector<std::uint32_t> next(layer.class_start.begin(), layer.class_start.end() - 1);
  for (int k = 0; k < per_layer_; ++k) {
    const auto& objects = layer.keyframes[static_cast<std::size_t>(k)].scene.objects;
    for (std::size_t j = 0; j < objects.size(); ++j) {
      const auto& o = objects[j];
      if (o.class_id < 0) continue;
      const Box g = o.box.scaled(similarity_.alpha);
      const auto object = static_cast<std::uint32_t>(std::min<std::size_t>(j, 255));
      postings_[next[static_cast<std::size_t>(o.class_id)]++] = {static_cast<std::uint32_t>(k) << 8 | object, g,
                                                                 g.area()};
    }
  }
}

std::span<const SceneIndex::Posting> SceneIndex::postings(const Layer& layer, int cls) const {
  const auto c = static_cast<std::size_t>(cls);
  return std::span<const Posting>(postings_).subspan(layer.class_start[c],
                                                     layer.class_start[c + 1] - layer.class_start[c]);
}

// The layer's objects grown, keyframe after keyframe (add_keyframes reads them).
void SceneIndex::add_objects(Layer& layer) const {
  std::size_t count = 0;
  for (const Keyframe& k : layer.keyframes) count += k.scene.objects.size();
  layer.objects.reserve(count);
  layer.first_object.reserve(layer.keyframes.size() + 1);
  layer.first_object.push_back(0);
  for (const Keyframe& k : layer.keyframes) {
    layer.most_objects = std::max(layer.most_objects, static_cast<int>(k.scene.objects.size()));
    for (const auto& o : k.scene.objects) {
      const Box g = o.box.scaled(similarity_.alpha);
      layer.objects.push_back({o.class_id < 0 ? -1 : o.class_id, g, g.area()});
    }
    layer.first_object.push_back(static_cast<int>(layer.objects.size()));
  }
}

namespace {
constexpr std::uint32_t kConflict = ~std::uint32_t{0};
constexpr std::int32_t kNoClass = std::numeric_limits<std::int32_t>::min();  // a current object's unknown class
}  // namespace

// The first of `postings` (of one class) in keyframe k or later.
std::size_t SceneIndex::first_posting(std::span<const Posting> postings, int k) {
  const std::uint32_t at = static_cast<std::uint32_t>(k) << 8;
  return static_cast<std::size_t>(std::lower_bound(postings.begin(), postings.end(), at,
                                                   [](const Posting& p, std::uint32_t a) { return p.at < a; }) -
                                  postings.begin());
}

// Adds one object's best overlap in keyframe k to its row.
void SceneIndex::add_max(int k, float best, int arg) const {
  const auto kk = static_cast<std::size_t>(k);
  std::uint64_t& word = touched_[kk / 64];
  Row& row = rows_[kk];
  if (!(word & (std::uint64_t{1} << (kk % 64)))) word |= std::uint64_t{1} << (kk % 64), row = Row{};
  row.sum += best;
  const std::uint32_t bit = arg < 32 ? (std::uint32_t{1} << arg) : 0;
  row.used = (bit == 0 || (row.used & bit)) ? kConflict : row.used | bit;
}

// One current object against the postings of its class in [lo, hi): a keyframe's postings are
// consecutive, so its best is the maximum of a run.
void SceneIndex::add_object(const Layer& layer, const Detection& o, int lo, int hi) const {
  if (o.class_id < 0 || o.class_id >= classes_) return;
  const std::span<const Posting> of_class = postings(layer, o.class_id);
  const Box g = o.box.scaled(similarity_.alpha);
  const float ga = g.area();
  const std::uint32_t end = static_cast<std::uint32_t>(hi) << 8;  // the first posting of keyframe hi
  int run = -1, arg = -1;
  float best = 0;
  for (auto it = of_class.begin() + static_cast<std::ptrdiff_t>(first_posting(of_class, lo));
       it != of_class.end() && it->at < end; ++it) {
    if (it->keyframe() != run) {
      if (arg >= 0) add_max(run, best, arg);
      run = it->keyframe(), best = 0, arg = -1;
    }
    const float s = grown_dice(g, ga, it->grown, it->grown_area);
    if (s > best) best = s, arg = it->object();
  }
  if (arg >= 0) add_max(run, best, arg);
}

// The objects against keyframes [lo, hi) read keyframe by keyframe: for a few keyframes (the
// probe of an experience not followed) cheaper than a search in each class's postings. Rows
// get the same maxima in the same order as from add_object. Branch-free but for the few pairs
// of one class: a branch per (object, taught object) mispredicts as often as the classes meet.
void SceneIndex::add_keyframes(const Layer& layer, const Scene& scene, int lo, int hi) const {
  const std::size_t m = scene.objects.size();
  current_.clear();
  for (const auto& o : scene.objects) {
    const Box g = o.box.scaled(similarity_.alpha);
    current_.push_back({o.class_id < 0 ? kNoClass : o.class_id, g, g.area()});  // kNoClass meets no taught class
  }
  best_.resize(m), arg_.resize(m);
  pairs_.resize(m * static_cast<std::size_t>(layer.most_objects));
  for (int k = lo; k < hi; ++k) {
    const int first = layer.first_object[static_cast<std::size_t>(k)];
    const int last = layer.first_object[static_cast<std::size_t>(k) + 1];
    std::size_t n = 0;  // pairs of one class, taught object after taught object
    for (int j = first; j < last; ++j) {
      const std::int32_t cls = layer.objects[static_cast<std::size_t>(j)].class_id;
      for (std::size_t o = 0; o < m; ++o) {
        pairs_[n] = {static_cast<std::int32_t>(o), j};
        n += current_[o].class_id == cls ? 1 : 0;
      }
    }
    std::fill(best_.begin(), best_.end(), 0.0f);
    std::fill(arg_.begin(), arg_.end(), -1);
    for (std::size_t p = 0; p < n; ++p) {  // for each object its taught ones in order: the first best wins
      const auto [o, j] = pairs_[p];
      const Grown& c = current_[static_cast<std::size_t>(o)];
      const Grown& t = layer.objects[static_cast<std::size_t>(j)];
      const float s = grown_dice(c.box, c.area, t.box, t.area);
      const bool better = s > best_[static_cast<std::size_t>(o)];
      best_[static_cast<std::size_t>(o)] = better ? s : best_[static_cast<std::size_t>(o)];
      arg_[static_cast<std::size_t>(o)] = better ? j - first : arg_[static_cast<std::size_t>(o)];
    }
    set_row(k, best_, arg_);
  }
}

// Row k from each current object's best overlap there (scene order; arg -1 and best 0 where
// it has none): as add_max for each object that has one, in order (adding 0 changes no sum).
void SceneIndex::set_row(int k, std::span<const float> best, std::span<const std::int32_t> arg) const {
  Row row;
  bool any = false;
  for (std::size_t o = 0; o < best.size(); ++o) {
    const std::int32_t a = arg[o];
    const bool has = a >= 0;
    const std::uint32_t bit = has && a < 32 ? std::uint32_t{1} << (a & 31) : 0;
    const bool conflict = has && (bit == 0 || (row.used & bit) != 0);
    row.used = conflict ? kConflict : row.used | bit;
    row.sum += best[o];
    any = any || has;
  }
  const auto kk = static_cast<std::size_t>(k);
  rows_[kk] = row;
  touched_[kk / 64] |= std::uint64_t{any} << (kk % 64);
}

// The cell of keyframe k from its row, 0 when under the floor.
float SceneIndex::cell(const Layer& layer, const Scene& scene, int k) const {
  const Row& row = rows_[static_cast<std::size_t>(k)];
  const int current = static_cast<int>(scene.objects.size());
  if (similarity_.scene_score != SceneScore::one_to_one) return row.sum / static_cast<float>(current);
  const int taught = layer.object_count(k);
  const float bound = row.sum / static_cast<float>(std::max(current, taught));
  if (bound < floor_) return 0;  // the row maxima bound the exact score from above
  if (row.used != kConflict) return bound;
  // The few keyframes with a conflict read their objects from the layer's compact array (no
  // keyframe's scene to fetch: after a global search most are out of the cache).
  const auto columns_of = [&](std::size_t g, OneToOne& m) { taught_objects(layer, k, m.group_class[g], m); };
  return match_grouped(current, taught, columns_of, one_to_one_);
}

// Keyframe k's objects of class cls as taught_of_class gives them (in scene order, grown);
// objects of no class (any negative id, -1 in the compact array) from the keyframe's scene.
void SceneIndex::taught_objects(const Layer& layer, int k, int cls, OneToOne& m) const {
  if (cls < 0) return taught_of_class(layer.keyframes[static_cast<std::size_t>(k)].scene, cls, similarity_.alpha, m);
  m.cols.clear(), m.grown_cols.clear(), m.area_cols.clear();
  const int first = layer.first_object[static_cast<std::size_t>(k)];
  const int last = layer.first_object[static_cast<std::size_t>(k) + 1];
  for (int j = first; j < last; ++j) {
    const Grown& o = layer.objects[static_cast<std::size_t>(j)];
    if (o.class_id != cls) continue;
    m.cols.push_back(j - first), m.grown_cols.push_back(o.box), m.area_cols.push_back(o.area);
  }
}

// Row maxima per keyframe give the exact one-to-one score whenever no two current objects
// want the same taught object; only keyframes with such a conflict pay for the assignment.
// Objects are added in scene order, the order scene_similarity sums in, so the floats agree.
SparseColumn SceneIndex::score(const Scene& scene, int lo, int hi) const {
  const std::pair<int, int> range{lo, hi};
  SparseColumn out;
  score_ranges(scene, {&range, 1}, out);
  return out;
}

void SceneIndex::score_ranges(const Scene& scene, std::span<const std::pair<int, int>> ranges,
                              SparseColumn& out) const {
  out.index.clear(), out.score.clear(), out.source.clear(), out.lo = out.hi = 0;
  bool any = false, prepared = false;
  for (auto [lo, hi] : ranges) {
    lo = std::max(lo, 0), hi = std::min(hi, keyframes_);
    if (lo >= hi) continue;
    out.lo = any ? out.lo : lo, out.hi = hi, any = true;
    while (lo < hi) {
      const int l = lo / per_layer_, base = l * per_layer_;
      const int end = std::min(hi, base + per_layer_);
      score_layer(scene, l, lo - base, end - base, prepared, out);
      lo = end;
    }
  }
}

// Keyframes [lo, hi) of one layer into `out` (numbered over the layers), the touched rows read
// back in order and their bits cleared for the next range.
void SceneIndex::score_layer(const Scene& scene, int l, int lo, int hi, bool& prepared, SparseColumn& out) const {
  if (scene.objects.empty()) return;
  const Layer& layer = layers_[static_cast<std::size_t>(l)];
  if (hi - lo <= kShortRange)
    add_keyframes(layer, scene, lo, hi);
  else
    for (const auto& o : scene.objects) add_object(layer, o, lo, hi);
  if (!prepared) prepare(scene, similarity_.alpha, one_to_one_), prepared = true;  // for keyframes with a conflict
  const int base = l * per_layer_;
  for (auto w = static_cast<std::size_t>(lo / 64); w <= static_cast<std::size_t>((hi - 1) / 64); ++w) {
    for (std::uint64_t bits = touched_[w]; bits != 0; bits &= bits - 1) {
      const int k = static_cast<int>(w * 64) + std::countr_zero(bits);
      const float s = cell(layer, scene, k);
      if (s > 0 && s >= floor_) out.index.push_back(base + k), out.score.push_back(s);
    }
    touched_[w] = 0;
  }
}

SparseColumn SceneIndex::score(const Scene& scene, int lo, int hi, std::optional<double> heading_rad,
                               double max_heading_difference_deg) const {
  const std::pair<int, int> range{lo, hi};
  return score(scene, {&range, 1}, heading_rad, max_heading_difference_deg);
}

SparseColumn SceneIndex::score(const Scene& scene, std::span<const std::pair<int, int>> ranges,
                               std::optional<double> heading_rad, double max_heading_difference_deg) const {
  SparseColumn col;
  score(scene, ranges, heading_rad, max_heading_difference_deg, col);
  return col;
}

void SceneIndex::score(const Scene& scene, std::span<const std::pair<int, int>> ranges,
                       std::optional<double> heading_rad, double max_heading_difference_deg, SparseColumn& col) const {
  score_ranges(scene, ranges, col);
  if (!heading_rad || max_heading_difference_deg <= 0) return;
  std::size_t kept = 0;
  for (std::size_t j = 0; j < col.index.size(); ++j) {
    const auto& taught = headings_[static_cast<std::size_t>(col.index[j])];
    if (!faces_within(heading_rad, taught, max_heading_difference_deg)) continue;
    col.index[kept] = col.index[j], col.score[kept] = col.score[j], ++kept;
  }
  col.index.resize(kept), col.score.resize(kept);
}

}  // namespace semvtr::detail
