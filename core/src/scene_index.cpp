#include "detail/scene_index.hpp"

#include <algorithm>
#include <bit>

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
    : route_(&route),
      similarity_(similarity),
      floor_(static_cast<float>(floor)),
      keyframes_(static_cast<int>(route.size())) {
  by_class_.resize(80);
  object_count_.resize(static_cast<std::size_t>(keyframes_));
  for (int k = 0; k < keyframes_; ++k) {
    const auto& objects = route.keyframes[static_cast<std::size_t>(k)].scene.objects;
    object_count_[static_cast<std::size_t>(k)] = static_cast<int>(objects.size());
    for (int j = 0; j < static_cast<int>(objects.size()); ++j) {
      const auto& o = objects[static_cast<std::size_t>(j)];
      if (o.class_id < 0) continue;
      if (static_cast<std::size_t>(o.class_id) >= by_class_.size()) by_class_.resize(o.class_id + 1);
      const Box g = o.box.scaled(similarity_.alpha);
      by_class_[static_cast<std::size_t>(o.class_id)].push_back({k, j, g, g.area()});
    }
  }
  rows_.resize(static_cast<std::size_t>(keyframes_));
  touched_.assign(static_cast<std::size_t>(keyframes_ / 64 + 1), 0);
}

namespace {
constexpr std::uint32_t kConflict = ~std::uint32_t{0};
}

// The first posting of class cls (a valid one) in keyframe k or later.
std::size_t SceneIndex::first_posting(int cls, int k) const {
  const auto& postings = by_class_[static_cast<std::size_t>(cls)];
  return static_cast<std::size_t>(
      std::lower_bound(postings.begin(), postings.end(), k, [](const Posting& p, int kk) { return p.keyframe < kk; }) -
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
void SceneIndex::add_object(const Detection& o, int lo, int hi) const {
  if (o.class_id < 0 || static_cast<std::size_t>(o.class_id) >= by_class_.size()) return;
  const auto& postings = by_class_[static_cast<std::size_t>(o.class_id)];
  const Box g = o.box.scaled(similarity_.alpha);
  const float ga = g.area();
  auto it = postings.begin() + static_cast<std::ptrdiff_t>(first_posting(o.class_id, lo));
  int run = -1, arg = -1;
  float best = 0;
  for (; it != postings.end() && it->keyframe < hi; ++it) {
    if (it->keyframe != run) {
      if (arg >= 0) add_max(run, best, arg);
      run = it->keyframe, best = 0, arg = -1;
    }
    const float s = grown_dice(g, ga, it->grown, it->grown_area);
    if (s > best) best = s, arg = it->object;
  }
  if (arg >= 0) add_max(run, best, arg);
}

// The cell of keyframe k from its row, 0 when under the floor.
float SceneIndex::cell(const Scene& scene, int k) const {
  const Row& row = rows_[static_cast<std::size_t>(k)];
  const int current = static_cast<int>(scene.objects.size());
  if (similarity_.scene_score != SceneScore::one_to_one) return row.sum / static_cast<float>(current);
  const float bound = row.sum / static_cast<float>(std::max(current, object_count_[static_cast<std::size_t>(k)]));
  if (bound < floor_) return 0;  // the row maxima bound the exact score from above
  if (row.used != kConflict) return bound;
  const auto columns_of = [&](std::size_t g, OneToOne&) { taught_columns(k, g); };
  return match_grouped(current, object_count_[static_cast<std::size_t>(k)], columns_of, one_to_one_);
}

// Each group's cursor at its class's first posting in keyframe lo or later.
void SceneIndex::start_groups(int lo) const {
  group_posting_.clear();
  for (int cls : one_to_one_.group_class) {
    if (cls < 0 || static_cast<std::size_t>(cls) >= by_class_.size()) {
      group_posting_.push_back(0);
      continue;
    }
    group_posting_.push_back(first_posting(cls, lo));
  }
}

// Keyframe k's objects of group g's class from the postings (already grown, in object order),
// so that the route itself is not read; keyframes come in order, so the cursor only advances.
void SceneIndex::taught_columns(int k, std::size_t g) const {
  OneToOne& m = one_to_one_;
  const int cls = m.group_class[g];
  if (cls < 0 || static_cast<std::size_t>(cls) >= by_class_.size())
    return taught_of_class(route_->keyframes[static_cast<std::size_t>(k)].scene, cls, similarity_.alpha, m);
  const auto& postings = by_class_[static_cast<std::size_t>(cls)];
  std::size_t& i = group_posting_[g];
  // Past a gap between ranges (ExperienceIndex) it jumps.
  if (i < postings.size() && postings[i].keyframe < k) i = first_posting(cls, k);
  m.cols.clear(), m.grown_cols.clear(), m.area_cols.clear();
  for (std::size_t j = i; j < postings.size() && postings[j].keyframe == k; ++j)
    m.cols.push_back(postings[j].object), m.grown_cols.push_back(postings[j].grown),
        m.area_cols.push_back(postings[j].grown_area);
}

// Row maxima per keyframe give the exact one-to-one score whenever no two current objects
// want the same taught object; only keyframes with such a conflict pay for the assignment.
// Objects are added in scene order, the order scene_similarity sums in, so the floats agree.
SparseColumn SceneIndex::score(const Scene& scene, int lo, int hi) const {
  const std::pair<int, int> range{lo, hi};
  return score_ranges(scene, {&range, 1});
}

SparseColumn SceneIndex::score_ranges(const Scene& scene, std::span<const std::pair<int, int>> ranges) const {
  SparseColumn out;
  bool any = false;
  for (auto [lo, hi] : ranges) {
    lo = std::max(lo, 0), hi = std::min(hi, keyframes_);
    if (lo >= hi) continue;
    out.lo = any ? out.lo : lo, out.hi = hi, any = true;
    for (const auto& o : scene.objects) add_object(o, lo, hi);
  }
  if (!any || scene.objects.empty()) return out;
  prepare(scene, similarity_.alpha, one_to_one_);  // for the keyframes with a conflict
  start_groups(out.lo);
  // Read the touched keyframes back in order, clearing the bits for the next call; a word two
  // ranges share is read once.
  std::size_t next_word = 0;
  for (auto [lo, hi] : ranges) {
    lo = std::max(lo, 0), hi = std::min(hi, keyframes_);
    if (lo >= hi) continue;
    for (auto w = std::max(next_word, static_cast<std::size_t>(lo / 64)); w <= static_cast<std::size_t>((hi - 1) / 64);
         ++w) {
      for (std::uint64_t bits = touched_[w]; bits != 0; bits &= bits - 1) {
        const int k = static_cast<int>(w * 64) + std::countr_zero(bits);
        const float s = cell(scene, k);
        if (s > 0 && s >= floor_) out.index.push_back(k), out.score.push_back(s);
      }
      touched_[w] = 0;
      next_word = w + 1;
    }
  }
  return out;
}

SparseColumn SceneIndex::score(const Scene& scene, int lo, int hi, std::optional<double> heading_rad,
                               double max_heading_difference_deg) const {
  const std::pair<int, int> range{lo, hi};
  return score(scene, {&range, 1}, heading_rad, max_heading_difference_deg);
}

SparseColumn SceneIndex::score(const Scene& scene, std::span<const std::pair<int, int>> ranges,
                               std::optional<double> heading_rad, double max_heading_difference_deg) const {
  SparseColumn col = score_ranges(scene, ranges);
  if (!heading_rad || max_heading_difference_deg <= 0) return col;
  std::size_t kept = 0;
  for (std::size_t j = 0; j < col.index.size(); ++j) {
    const auto& taught = route_->keyframes[static_cast<std::size_t>(col.index[j])].heading_rad;
    if (!faces_within(heading_rad, taught, max_heading_difference_deg)) continue;
    col.index[kept] = col.index[j], col.score[kept] = col.score[j], ++kept;
  }
  col.index.resize(kept), col.score.resize(kept);
  return col;
}

}  // namespace semvtr::detail
