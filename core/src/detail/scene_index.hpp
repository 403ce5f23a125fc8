#pragma once
// Keyframes indexed by class, so that an observation scores only the keyframes that share a
// class with it, and the resulting sparse score column.

#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "detail/one_to_one.hpp"
#include "semvtr/core/config.hpp"
#include "semvtr/core/types.hpp"

namespace semvtr::detail {

// Scores of one observation against keyframes [lo, hi); keyframes absent from `index` score 0.
struct SparseColumn {
  std::vector<std::int32_t> index;  // ascending keyframe indices
  std::vector<float> score;         // S_I, > 0
  int lo = 0, hi = 0;               // coverage: keyframes that were scored (the hull of several ranges)
  // Per entry, the scene that scored it (ExperienceIndex): 0 the teach, e + 1 the route's
  // experience e. Empty when every entry is the teach's.
  std::vector<std::int16_t> source;
  bool covers(int a, int b) const { return lo <= a && b <= hi; }
  float at(int k) const;  // 0 when absent or outside coverage
  // The experience that scored keyframe k (an index into Route::experiences), -1 for the teach
  // or when k is absent.
  int experience_at(int k) const;
};

class SceneIndex {
 public:
  // Scores below `floor` are dropped from columns.
  SceneIndex(const Route& route, SimilarityConfig similarity, double floor);
  // Layers of the same keyframes (ExperienceIndex: the teach, then each experience), numbered
  // layer after layer: layer l's keyframe k is l * n + k, n a layer's keyframes. Each layer has
  // its own postings, so scoring a range in one layer reads none of the others'. The layers
  // must outlive the index; throws std::invalid_argument for layers of different lengths.
  SceneIndex(std::vector<std::span<const Keyframe>> layers, SimilarityConfig similarity, double floor);
  // Scores `scene` against keyframes [lo, hi) (clamped to the route).
  SparseColumn score(const Scene& scene, int lo, int hi) const;
  // The sequence matcher's cells: as above, and keyframes taught facing farther than
  // max_heading_difference_deg from `heading_rad` score 0 (faces_within): they show other
  // things, however alike the boxes look. The route audit scores keyframes with this too.
  SparseColumn score(const Scene& scene, int lo, int hi, std::optional<double> heading_rad,
                     double max_heading_difference_deg) const;
  // The same over several ranges [lo, hi) of keyframes at once, ascending and apart, a range
  // running into the next layer split there: the observation is prepared once.
  SparseColumn score(const Scene& scene, std::span<const std::pair<int, int>> ranges, std::optional<double> heading_rad,
                     double max_heading_difference_deg) const;
  // The same into `out`, its buffers reused (ExperienceIndex scores every observation so).
  void score(const Scene& scene, std::span<const std::pair<int, int>> ranges, std::optional<double> heading_rad,
             double max_heading_difference_deg, SparseColumn& out) const;
  int size() const { return keyframes_; }  // keyframes of all layers

 private:
  // One object of one class in one keyframe: the keyframe and the object's index in its scene
  // packed (keyframe << 8 | object; objects from the 256th on are 255, past the 32 a row keeps
  // a bit for, so they count as a conflict as before), its box grown by alpha and that box's
  // area. 24 bytes: ten experiences' postings fit a core's L2 beside the local search's data.
  struct Posting {
    std::uint32_t at;
    Box grown;
    float grown_area;
    int keyframe() const { return static_cast<int>(at >> 8); }
    int object() const { return static_cast<int>(at & 255); }
  };
  // The row maxima summed so far for one keyframe: each current object's best taught object.
  // used has a bit per taught object taken; all bits set when two objects want the same one
  // or one past the 32nd (then only the assignment gives the exact score). 8 bytes, as the
  // rows are walked once per current object.
  struct Row {
    std::uint32_t used = 0;
    float sum = 0;
  };
  // An object with its box grown by alpha (and that box's area).
  struct Grown {
    std::int32_t class_id;
    Box box;
    float area;
  };
  struct Layer {
    std::span<const Keyframe> keyframes;
    std::vector<std::uint32_t> class_start;  // class c's postings are postings_[class_start[c], class_start[c + 1])
    std::vector<Grown> objects;              // keyframe after keyframe, in scene order
    std::vector<int> first_object;           // keyframe k's are [first_object[k], first_object[k + 1])
    int most_objects = 0;                    // in one keyframe
    int object_count(int k) const {
      return first_object[static_cast<std::size_t>(k) + 1] - first_object[static_cast<std::size_t>(k)];
    }
  };
  std::span<const Posting> postings(const Layer& layer, int cls) const;  // of a class in [0, classes_)
  void add_postings(Layer& layer);
  void taught_objects(const Layer& layer, int k, int cls, OneToOne& m) const;
  void add_object(const Layer& layer, const Detection& o, int lo, int hi) const;
  void add_max(int k, float best, int arg) const;
  float cell(const Layer& layer, const Scene& scene, int k) const;
  void score_ranges(const Scene& scene, std::span<const std::pair<int, int>> ranges, SparseColumn& out) const;
  void score_layer(const Scene& scene, int layer, int lo, int hi, bool& prepared, SparseColumn& out) const;
  static std::size_t first_posting(std::span<const Posting> postings, int k);
  void add_objects(Layer& layer) const;
  void add_keyframes(const Layer& layer, const Scene& scene, int lo, int hi) const;
  void set_row(int k, std::span<const float> best, std::span<const std::int32_t> arg) const;
  // Ranges of at most this many keyframes are read keyframe by keyframe (add_keyframes).
  static constexpr int kShortRange = 12;

  SimilarityConfig similarity_;
  float floor_ = 0;
  int per_layer_ = 0;  // keyframes of a layer
  int keyframes_ = 0;  // of all layers
  int classes_ = 0;    // class ids with postings: [0, classes_)
  std::vector<Layer> layers_;
  // Every layer's postings in one block, layer after layer, class after class, each class's by
  // keyframe; and each keyframe's heading by its number over the layers (the heading gate reads
  // these, not the keyframes).
  std::vector<Posting> postings_;
  std::vector<std::optional<double>> headings_;
  // Scratch reused across calls (score() is logically const), one layer's worth (layers are
  // scored one after another); touched_ is clear between calls.
  mutable std::vector<Row> rows_;
  mutable std::vector<std::uint64_t> touched_;  // a bit per keyframe of the layer with a row
  mutable OneToOne one_to_one_;
  // add_keyframes: the current objects grown, each one's best taught object so far, and the
  // (current, taught) pairs of one class in one keyframe.
  mutable std::vector<Grown> current_;
  mutable std::vector<float> best_;
  mutable std::vector<std::int32_t> arg_;
  mutable std::vector<std::pair<std::int32_t, std::int32_t>> pairs_;
};

}  // namespace semvtr::detail
