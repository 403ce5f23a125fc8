#include "semvtr/core/sequence_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numeric>

#include "detail/experience_index.hpp"
#include "detail/line_search.hpp"
#include "detail/scene_index.hpp"
#include "semvtr/core/odometer.hpp"
#include "semvtr/core/similarity.hpp"

namespace semvtr {

using detail::SparseColumn;

struct SequenceMatcher::Impl {
  std::shared_ptr<const Route> route;
  MatcherConfig config;
  SimilarityConfig similarity;
  detail::ExperienceIndex index;  // the teach and the route's experiences
  detail::LineSearch search;
  struct Observation {
    Scene scene;
    std::optional<double> heading_rad;
    SparseColumn column;
  };
  std::deque<Observation> window;  // oldest first
  struct Fix {
    int index;                         // the matched keyframe
    std::optional<double> odometer_m;  // the vehicle's path length then
  };
  std::deque<Fix> history;           // last matches (localized only)
  std::vector<double> teach_path;    // each keyframe's odometer reading; empty unless all have one
  std::optional<double> odometer_m;  // the newest observation's
  // turn_translation_gate_deg: each keyframe's teach translation (its odometer less the turn
  // credit; empty when off or without readings or headings) and whether it lies on a straight leg
  std::vector<double> teach_translation;
  std::vector<bool> straight;
  std::optional<double> translation_m;  // the newest observation's
  struct Anchor {
    int index;             // the last fix on a straight leg
    double translation_m;  // the vehicle's translation then
  };
  std::optional<Anchor> anchor;
  std::optional<MatchResult> last;
  int misses = 0;
  int gated = 0;       // fixes in a row that ran ahead of the path flown (prior_odometry_gate_m)
  int last_index = 0;  // the last localized keyframe since the reset (the route's start before)
  // Per experience, its own best cell near the prior centre, averaged over the observations
  // it was scored there (newest weighted most): experiences_followed follows the best ones.
  std::vector<double> merit;
  std::vector<bool> measured;
  std::size_t next_probe = 0;             // the experience probed next, round the others
  int since_probe = 0;                    // local observations since the last probe
  detail::ExperienceSelection selection;  // what columns scored now read
  std::vector<float> probe_best;          // scratch: each experience's best cell in the probe

  CameraLens lens;
  // Each keyframe's taught heading as a unit vector (0, 0 when unknown), for the turned scoring.
  std::vector<std::pair<double, double>> facing;
  double turned_cos = 1, gate_cos = -2;               // cos of score_turned_min_deg and of the heading gate
  mutable std::vector<std::pair<int, Scene>> turned;  // scratch: the view turned per bucket

  Impl(std::shared_ptr<const Route> r, MatcherConfig m, SimilarityConfig s, CameraLens l, double turn_m_per_rad)
      : route(std::move(r)),
        config(m),
        similarity(s),
        index(*route, s, m.cell_floor),
        search(static_cast<int>(route->size()), m),
        merit(route->experiences.size(), 0.0),
        measured(route->experiences.size(), false),
        lens(l) {
    for (const Keyframe& k : route->keyframes) {
      if (!k.odometer_m) {
        teach_path.clear();
        break;
      }
      teach_path.push_back(*k.odometer_m);
    }
    if (config.turn_translation_gate_deg > 0) translation_per_keyframe(turn_m_per_rad);
    turned_cos = std::cos(deg_to_rad(config.score_turned_min_deg));
    if (config.max_heading_difference_deg > 0) gate_cos = std::cos(deg_to_rad(config.max_heading_difference_deg));
    if (config.score_turned_min_deg > 0)
      for (const Keyframe& k : route->keyframes)
        facing.push_back(k.heading_rad ? std::pair{std::cos(*k.heading_rad), std::sin(*k.heading_rad)}
                                       : std::pair{0.0, 0.0});
  }

  int size() const { return static_cast<int>(route->size()); }

  // The teach's translation at each keyframe: its odometer's steps less their turn credit (the
  // headings' change between keyframes), and the keyframes on straight legs.
  void translation_per_keyframe(double turn_m_per_rad) {
    const auto& kf = route->keyframes;
    if (teach_path.empty() ||
        std::any_of(kf.begin(), kf.end(), [](const Keyframe& k) { return !k.heading_rad.has_value(); }))
      return;
    teach_translation = taught_translation(*route, turn_m_per_rad);
    const int reach = config.turn_translation_straight_keyframes;
    const double half = deg_to_rad(config.turn_translation_gate_deg) / 2;
    straight.assign(kf.size(), true);
    for (int k = 0; k < size(); ++k)
      for (int j = std::max(0, k - reach); j <= std::min(size() - 1, k + reach); ++j)
        if (std::abs(heading_turn(*kf[static_cast<std::size_t>(j)].heading_rad,
                                  *kf[static_cast<std::size_t>(k)].heading_rad)) > half)
          straight[static_cast<std::size_t>(k)] = false;
  }

  PriorBand prior() const {
    PriorBand band;
    if (static_cast<int>(history.size()) < std::max(1, config.prior_min_matches)) {
      if (config.relocalization_prior_sigma > 0)
        band = {true, static_cast<double>(last_index), config.relocalization_prior_sigma};
      return band;
    }
    const double n = static_cast<double>(history.size());
    const double mean =
        std::accumulate(history.begin(), history.end(), 0.0, [](double a, const Fix& f) { return a + f.index; }) / n;
    const double v = last ? last->velocity : 0.0;
    band.active = true;
    if (const auto along = odometry_center())
      band.center = *along;
    else
      band.center = config.prior_predict ? mean + v * (n + 1.0) / 2.0 : mean + config.prior_lead;
    band.sigma = config.prior_sigma;
    return band;
  }

  bool odometry_on() const { return config.prior_odometry && !teach_path.empty() && odometer_m.has_value(); }

  // Whether the newest observation itself scores at (or next to) keyframe k: a line carried by
  // older observations through a blind one is no fix for the odometer to count from.
  bool seen_where_matched(int k) const {
    const SparseColumn& newest = window.back().column;
    return newest.at(k - 1) > 0 || newest.at(k) > 0 || newest.at(k + 1) > 0;
  }

  // Where the path flown since each recent match puts the newest observation, averaged over the
  // matches: the teach's odometer reading at the match plus what was flown since, as a keyframe.
  std::optional<double> odometry_center() const {
    if (!odometry_on() || history.empty()) return std::nullopt;
    double sum = 0;
    for (const Fix& f : history) {
      if (!f.odometer_m) return std::nullopt;
      sum += teach_path[static_cast<std::size_t>(f.index)] - *f.odometer_m;
    }
    return keyframe_at_path(sum / static_cast<double>(history.size()) + *odometer_m);
  }

  // The fractional keyframe whose teach odometer reading is path_m (the route's ends beyond it).
  double keyframe_at_path(double path_m) const {
    const auto it = std::lower_bound(teach_path.begin(), teach_path.end(), path_m);
    if (it == teach_path.begin()) return 0.0;
    if (it == teach_path.end()) return static_cast<double>(teach_path.size() - 1);
    const double hi = *it, lo = *(it - 1);
    const double j = static_cast<double>(it - teach_path.begin());
    return hi > lo ? j - 1 + (path_m - lo) / (hi - lo) : j;
  }

  // The teach's odometer reading at a fractional keyframe.
  double path_at(double k) const {
    const auto i = static_cast<std::size_t>(std::clamp(std::floor(k), 0.0, static_cast<double>(teach_path.size() - 1)));
    const std::size_t j = std::min(i + 1, teach_path.size() - 1);
    return teach_path[i] + (k - static_cast<double>(i)) * (teach_path[j] - teach_path[i]);
  }

  KeyframeIndex held_to_path(KeyframeIndex k, double max_ahead_m) const {
    const auto along = odometry_center();
    if (!along) return k;
    const double limit = keyframe_at_path(path_at(*along) + max_ahead_m);
    return KeyframeIndex{std::min(k.value, static_cast<int>(std::floor(limit + 1e-9)))};
  }

  // The last keyframe from `along` up to k before the first at which the taught heading has turned
  // more than max_turn_rad from its heading at `along`; k where the path between turns less.
  int before_turn(int k, double along, double max_turn_rad) const {
    const auto& kf = route->keyframes;
    const int a = std::clamp(static_cast<int>(std::lround(along)), 0, size() - 1);
    const auto& from = kf[static_cast<std::size_t>(a)].heading_rad;
    if (!from) return k;
    for (int j = a + 1; j <= k; ++j)
      if (const auto& h = kf[static_cast<std::size_t>(j)].heading_rad;
          h && std::abs(heading_turn(*h, *from)) > max_turn_rad)
        return j - 1;
    return k;
  }

  KeyframeIndex held_before_turn(KeyframeIndex k, double max_turn_deg) const {
    if (max_turn_deg <= 0) return k;
    const auto along = odometry_center();
    return along ? KeyframeIndex{before_turn(k.value, *along, deg_to_rad(max_turn_deg))} : k;
  }

  // The last keyframe whose teach translation the translation flown since the anchor covers,
  // with the slack (a share of it for the two odometers' scale errors).
  int translation_reach() const {
    const double flown = std::max(0.0, *translation_m - anchor->translation_m);
    const double covered = teach_translation[static_cast<std::size_t>(anchor->index)] + flown +
                           config.turn_translation_slack_m + config.turn_translation_slack_fraction * flown;
    const auto it = std::upper_bound(teach_translation.begin(), teach_translation.end(), covered);
    return static_cast<int>(it - teach_translation.begin()) - 1;
  }

  int held_in_turn(int k) const {
    if (teach_translation.empty() || !anchor || !translation_m || k <= anchor->index) return k;
    const int turn = before_turn(k, anchor->index, deg_to_rad(config.turn_translation_gate_deg));
    return turn >= k ? k : std::min(k, std::max(turn, translation_reach()));
  }

  // The fix the prior counts: the match, held in a turn by the translation flown; a fix on a
  // straight leg that was not held is the next anchor (a global fix starts anew).
  int fix_in_turn(const MatchResult& r) {
    if (teach_translation.empty()) return r.index.value;
    if (!r.local) anchor.reset();
    const int k = r.index.value, held = held_in_turn(k);
    if (held == k && straight[static_cast<std::size_t>(k)] && translation_m) anchor = Anchor{k, *translation_m};
    return config.turn_translation_prior ? held : k;
  }

  // Whether fix k lies farther ahead of where the path flown put the drone (`along`) than the gate
  // allows, or past a turn of the taught path from there: look-alike views ahead (or the turn's
  // views, seen yawing) would drag the prior after them. Believed after a window of them.
  bool runs_ahead_of_path(int k, std::optional<double> along) {
    if (!along || !odometry_on()) return false;
    const bool far = config.prior_odometry_gate_m > 0 &&
                     teach_path[static_cast<std::size_t>(k)] - path_at(*along) > config.prior_odometry_gate_m;
    const bool turned =
        config.prior_turn_gate_deg > 0 && before_turn(k, *along, deg_to_rad(config.prior_turn_gate_deg)) < k;
    if (!(far || turned) || ++gated > config.window) {
      gated = 0;
      return false;
    }
    return true;
  }

  // Rows a column may be read at while it stays in the window and the search follows the route.
  int pad() const {
    return static_cast<int>(std::ceil((config.velocity_max - config.velocity_min) * config.window)) + 2;
  }

  // Makes every column cover what a search over ends [lo, hi) reads.
  void cover(int lo, int hi) {
    const int n = static_cast<int>(window.size());
    for (int age = 0; age < n; ++age) {
      auto& obs = window[static_cast<std::size_t>(n - 1 - age)];
      const auto [need_lo, need_hi] = search.rows_read(lo, hi, age);
      const int a = std::clamp(need_lo, 0, size()), b = std::clamp(need_hi, 0, size());
      if (a >= b || obs.column.covers(a, b)) continue;
      const int new_lo = std::max(0, (obs.column.hi > obs.column.lo ? std::min(a, obs.column.lo) : a) - pad());
      const int new_hi = std::min(size(), (obs.column.hi > obs.column.lo ? std::max(b, obs.column.hi) : b) + pad());
      obs.column = score(obs, new_lo, new_hi);
    }
  }

  SparseColumn score(const Observation& obs, int lo, int hi, std::vector<float>* probe_best = nullptr) const {
    return score_scene(obs.scene, obs.heading_rad, lo, hi, selection, probe_best);
  }

  // The bucket of the turn from `heading` to keyframe k's taught heading (0: scored as seen): the
  // turn is small, unknown or past the heading gate (which scores the keyframe 0 anyway).
  int turn_bucket(int k, double c, double s) const {
    const auto [kc, ks] = facing[static_cast<std::size_t>(k)];
    const double dot = kc * c + ks * s;  // cos of the turn
    if ((kc == 0 && ks == 0) || dot >= turned_cos || dot < gate_cos) return 0;
    const double turn = std::atan2(c * ks - s * kc, dot);  // to the keyframe's heading, ccw positive
    return static_cast<int>(std::lround(rad_to_deg(turn) / config.score_turned_bucket_deg));
  }

  // `scene` turned by `bucket` multiples of score_turned_bucket_deg, turned once per call.
  const Scene& turned_scene(const Scene& scene, int bucket) const {
    for (const auto& [b, t] : turned)
      if (b == bucket) return t;
    const double turn = deg_to_rad(bucket * config.score_turned_bucket_deg);
    return turned.emplace_back(bucket, turned_view(scene, turn, route->camera, lens)).second;
  }

  // The cells of `scene` over [lo, hi): each run of keyframes in one turn bucket against the view
  // turned by it (score_turned_min_deg), the columns joined; one call as seen when no run turns.
  SparseColumn score_scene(const Scene& scene, std::optional<double> heading, int lo, int hi,
                           const detail::ExperienceSelection& chosen, std::vector<float>* probe_best) const {
    const auto as_seen = [&](const Scene& view, int a, int b, std::vector<float>* best) {
      return index.score(view, a, b, heading, config.max_heading_difference_deg, chosen, best);
    };
    lo = std::max(lo, 0), hi = std::min(hi, size());
    if (facing.empty() || !heading || lo >= hi) return as_seen(scene, lo, hi, probe_best);
    const double c = std::cos(*heading), s = std::sin(*heading);
    std::vector<std::pair<int, int>> runs;  // (first keyframe, bucket)
    for (int k = lo; k < hi; ++k)
      if (const int b = turn_bucket(k, c, s); runs.empty() || runs.back().second != b) runs.emplace_back(k, b);
    if (runs.size() == 1 && runs[0].second == 0) return as_seen(scene, lo, hi, probe_best);
    turned.clear();
    SparseColumn out;
    out.lo = lo, out.hi = hi;
    std::vector<float> best;
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const auto [a, b] = runs[r];
      const int end = r + 1 < runs.size() ? runs[r + 1].first : hi;
      const SparseColumn part = as_seen(b == 0 ? scene : turned_scene(scene, b), a, end, probe_best ? &best : nullptr);
      out.index.insert(out.index.end(), part.index.begin(), part.index.end());
      out.score.insert(out.score.end(), part.score.begin(), part.score.end());
      out.source.insert(out.source.end(), part.source.begin(), part.source.end());
      if (!probe_best) continue;
      if (r == 0) *probe_best = best;
      for (std::size_t e = 0; e < best.size() && e < probe_best->size(); ++e)
        (*probe_best)[e] = std::max((*probe_best)[e], best[e]);
    }
    return out;
  }

  // Localized on a route with more experiences than are followed: the best merits (the newer on
  // a tie, unmeasured last) over the whole window, the next of the others near the prior centre
  // (every experience_probe_every-th time).
  // Else every experience everywhere.
  void select(bool local, const PriorBand& band) {
    const int followed = config.experiences_followed;
    selection.followed.clear(), selection.probed.clear();
    selection.every = !local || followed <= 0 || static_cast<int>(merit.size()) <= followed;
    if (selection.every) return;
    const auto value = [&](std::size_t e) { return measured[e] ? merit[e] : -1.0; };
    const auto is_followed = [&](std::size_t e) {
      return std::find(selection.followed.begin(), selection.followed.end(), static_cast<int>(e)) !=
             selection.followed.end();
    };
    selection.probe_lo = static_cast<int>(std::floor(band.center)) - config.experience_probe_radius;
    selection.probe_hi = static_cast<int>(std::ceil(band.center)) + config.experience_probe_radius + 1;
    for (int j = 0; j < followed; ++j) {
      std::size_t best = merit.size();
      for (std::size_t e = merit.size(); e-- > 0;)
        if (!is_followed(e) && (best == merit.size() || value(e) > value(best))) best = e;
      selection.followed.push_back(static_cast<int>(best));
    }
    if (++since_probe < config.experience_probe_every) return;  // no other this time: the followed are rated
    since_probe = 0;
    while (is_followed(next_probe % merit.size())) ++next_probe;
    selection.probed.push_back(static_cast<int>(next_probe++ % merit.size()));
  }

  // Each experience scored near the prior centre (probe_best >= 0) updates its merit.
  void rate(const std::vector<float>& probe_best) {
    for (std::size_t e = 0; e < probe_best.size() && e < merit.size(); ++e) {
      if (probe_best[e] < 0) continue;
      merit[e] = measured[e] ? 0.7 * merit[e] + 0.3 * probe_best[e] : probe_best[e];
      measured[e] = true;
    }
  }

  // After a global fix: every experience's merit near it, for the local searches that follow.
  void rate_at(int k) {
    if (config.experiences_followed <= 0 || static_cast<int>(merit.size()) <= config.experiences_followed) return;
    detail::ExperienceSelection s;
    s.probe_lo = k - config.experience_probe_radius, s.probe_hi = k + config.experience_probe_radius + 1;
    const Observation& newest = window.back();
    score_scene(newest.scene, newest.heading_rad, s.probe_lo, s.probe_hi, s, &probe_best);
    rate(probe_best);
  }

  MatchResult run(int lo, int hi, const PriorBand& band, bool local) {
    cover(lo, hi);
    std::vector<const SparseColumn*> columns;
    for (const auto& o : window) columns.push_back(&o.column);
    MatchResult r = search.best(columns, lo, hi, band);
    r.local = local;
    r.observations = static_cast<int>(window.size());
    r.localized =
        r.observations >= config.window && r.score >= config.min_score && r.margin >= config.min_margin &&
        (!history.empty() || static_cast<int>(window.back().scene.objects.size()) >= config.relocalize_min_objects);
    return r;
  }

  MatchResult add(const Scene& scene, std::optional<double> heading_rad, std::optional<double> odometer,
                  std::optional<double> translation) {
    odometer_m = odometer;
    translation_m = translation;
    const auto along = odometry_center();  // before this observation's fix
    const PriorBand band = prior();
    const bool local = band.active && config.local_search && last && last->localized;
    int lo = 0, hi = size();
    if (local) {
      lo = std::max(0, static_cast<int>(std::floor(band.center)) - config.local_radius);
      hi = std::min(size(), static_cast<int>(std::ceil(band.center)) + config.local_radius + 1);
    }
    // Score the new observation only where this search reads it; older columns stay as they are.
    select(local, band);
    const auto [row_lo, row_hi] = search.rows_read(lo, hi, 0);
    window.push_back({scene, heading_rad, {}});
    window.back().column = score(window.back(), row_lo - pad(), row_hi + pad(), &probe_best);
    if (!selection.all()) rate(probe_best);
    while (static_cast<int>(window.size()) > config.window) window.pop_front();

    MatchResult r = run(lo, hi, band, local);
    const bool collapsed = local && (!r.localized || r.score < config.local_collapse * last->score);
    if (collapsed) {
      select(false, band);  // what the global search scores anew reads every experience
      r = run(0, size(), band, false);
    }
    if (selection.all() && r.localized) rate_at(r.index.value);

    if (r.localized) {
      misses = 0;
      last_index = r.index.value;
      const int fix = fix_in_turn(r);
      if ((!odometry_on() || seen_where_matched(r.index.value)) && !runs_ahead_of_path(fix, along))
        history.push_back({fix, odometer});
      while (static_cast<int>(history.size()) > config.prior_history) history.pop_front();
    } else if (++misses >= config.window) {
      history.clear();  // lost for a whole window: the prior no longer means anything
      anchor.reset();
    }
    r.experience = window.back().column.experience_at(r.index.value);
    last = r;
    return r;
  }

  HeatmapWindow heatmap(int max_rows) const {
    HeatmapWindow h;
    h.best = last;
    h.prior = prior();
    h.cols = static_cast<int>(window.size());
    int first = 0, end = size();
    if (last && last->localized) {
      first = std::max(0, last->index.value - 60);
      end = std::min(size(), last->index.value + 60);
    }
    h.first_keyframe = first;
    h.bin = std::max(1, (end - first + max_rows - 1) / std::max(1, max_rows));
    h.rows = (end - first + h.bin - 1) / h.bin;
    h.values.assign(static_cast<std::size_t>(h.rows) * static_cast<std::size_t>(h.cols), 0.0f);
    for (int c = 0; c < h.cols; ++c) {
      const auto& col = window[static_cast<std::size_t>(c)].column;
      auto it = std::lower_bound(col.index.begin(), col.index.end(), first);
      for (; it != col.index.end() && *it < end; ++it) {
        const auto r = static_cast<std::size_t>((*it - first) / h.bin);
        float& cell = h.values[r * static_cast<std::size_t>(h.cols) + static_cast<std::size_t>(c)];
        cell = std::max(cell, col.score[static_cast<std::size_t>(it - col.index.begin())]);
      }
    }
    return h;
  }
};

SequenceMatcher::SequenceMatcher(std::shared_ptr<const Route> route, MatcherConfig matcher, SimilarityConfig similarity,
                                 CameraLens lens, double teach_turn_m_per_rad)
    : impl_(std::make_unique<Impl>(std::move(route), matcher, similarity, lens, teach_turn_m_per_rad)) {}
SequenceMatcher::~SequenceMatcher() = default;
SequenceMatcher::SequenceMatcher(SequenceMatcher&&) noexcept = default;
SequenceMatcher& SequenceMatcher::operator=(SequenceMatcher&&) noexcept = default;

MatchResult SequenceMatcher::add_observation(const Scene& scene, std::optional<double> heading_rad,
                                             std::optional<double> odometer_m, std::optional<double> translation_m) {
  return impl_->add(scene, heading_rad, odometer_m, translation_m);
}

void SequenceMatcher::reset() {
  impl_->window.clear();
  impl_->history.clear();
  impl_->last.reset();
  impl_->misses = 0;
  impl_->gated = 0;
  impl_->last_index = 0;
  impl_->since_probe = 0;
  impl_->odometer_m.reset();
  impl_->translation_m.reset();
  impl_->anchor.reset();
  std::fill(impl_->measured.begin(), impl_->measured.end(), false);
}

std::optional<MatchResult> SequenceMatcher::last() const { return impl_->last; }
PriorBand SequenceMatcher::prior() const { return impl_->prior(); }
std::optional<double> SequenceMatcher::along_track() const { return impl_->odometry_center(); }
KeyframeIndex SequenceMatcher::held_to_path(KeyframeIndex k, double max_ahead_m) const {
  return impl_->held_to_path(k, max_ahead_m);
}
KeyframeIndex SequenceMatcher::held_before_turn(KeyframeIndex k, double max_turn_deg) const {
  return impl_->held_before_turn(k, max_turn_deg);
}
KeyframeIndex SequenceMatcher::held_in_turn(KeyframeIndex k) const {
  return KeyframeIndex{impl_->held_in_turn(k.value)};
}
HeatmapWindow SequenceMatcher::heatmap(int max_rows) const { return impl_->heatmap(max_rows); }
const Route& SequenceMatcher::route() const { return *impl_->route; }

MatchResult brute_force_match(const Route& route, const std::vector<Scene>& window, const MatcherConfig& matcher,
                              const SimilarityConfig& similarity, const PriorBand& prior) {
  const int n = static_cast<int>(route.size());
  std::vector<SparseColumn> dense;
  for (const auto& scene : window) {
    SparseColumn col;
    col.lo = 0, col.hi = n;
    for (int k = 0; k < n; ++k) {
      const float s = scene_similarity(scene, route.keyframes[static_cast<std::size_t>(k)].scene, similarity);
      if (s > 0 && s >= static_cast<float>(matcher.cell_floor)) col.index.push_back(k), col.score.push_back(s);
    }
    dense.push_back(std::move(col));
  }
  return detail::brute_force_lines(dense, n, matcher, prior);
}

}  // namespace semvtr
