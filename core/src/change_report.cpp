#include "semvtr/core/change_report.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "detail/config_fields.hpp"
#include "semvtr/core/json_reader.hpp"

namespace semvtr {

using nlohmann::json;

std::string_view to_string(ObjectChange change) {
  switch (change) {
    case ObjectChange::as_taught:
      return "as_taught";
    case ObjectChange::displaced:
      return "displaced";
    case ObjectChange::missing:
      return "missing";
    case ObjectChange::not_viewed:
      return "not_viewed";
  }
  return "not_viewed";
}

int ChangeReport::count(ObjectChange change) const {
  return static_cast<int>(
      std::count_if(objects.begin(), objects.end(), [&](const TaughtObject& o) { return o.change == change; }));
}

namespace {

// One object followed over frames (keyframes, or repeat ticks).
struct Track {
  int class_id = -1;
  std::string class_name;
  std::vector<std::pair<int, Box>> boxes;  // (frame, box), frames ascending
};

// Follows each class's boxes over `frames` in order: a box joins the open track of its class it
// overlaps best (grown IoU >= iou, one box per track and frame) whose last box is at most `gap`
// frames back, else starts a track. `owner[f][i]` receives the track of frames[f][i].
std::vector<Track> follow(const std::vector<std::vector<const Detection*>>& frames, float grow, float iou, int gap,
                          std::vector<std::vector<int>>* owner) {
  std::vector<Track> tracks;
  std::vector<int> open;  // tracks that may still continue
  if (owner) owner->assign(frames.size(), {});
  for (int f = 0; f < int(frames.size()); ++f) {
    const auto& dets = frames[f];
    std::erase_if(open, [&](int t) { return f - tracks[t].boxes.back().first > gap + 1; });
    struct Pair {
      float iou;
      int track, det;
    };
    std::vector<Pair> pairs;
    for (int t : open)
      for (int d = 0; d < int(dets.size()); ++d)
        if (dets[d]->class_id == tracks[t].class_id) {
          const float v = grown_iou(tracks[t].boxes.back().second, dets[d]->box, grow);
          if (v >= iou) pairs.push_back({v, t, d});
        }
    std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.iou > b.iou; });
    std::vector<int> of(dets.size(), -1);
    std::vector<char> used_track(tracks.size(), 0);
    for (const Pair& p : pairs)
      if (of[p.det] < 0 && !used_track[p.track]) {
        of[p.det] = p.track;
        used_track[p.track] = 1;
        tracks[p.track].boxes.emplace_back(f, dets[p.det]->box);
      }
    for (int d = 0; d < int(dets.size()); ++d)
      if (of[d] < 0) {
        of[d] = int(tracks.size());
        tracks.push_back({dets[d]->class_id, dets[d]->class_name, {{f, dets[d]->box}}});
        open.push_back(of[d]);
      }
    if (owner) (*owner)[f] = std::move(of);
  }
  return tracks;
}

// The taught tracks with their boxes by keyframe (kept for the report's look-ups).
struct Taught {
  TaughtTracks tracks;
  std::vector<std::vector<std::pair<int, Box>>> boxes;  // per object: (keyframe, box)
};

Taught build_taught(const Route& route, const ChangeReport::Config& c) {
  std::vector<std::vector<const Detection*>> frames(route.size());
  for (std::size_t k = 0; k < route.size(); ++k)
    for (const Detection& d : route.keyframes[k].scene.objects) frames[k].push_back(&d);
  std::vector<std::vector<int>> owner;
  std::vector<Track> all = follow(frames, c.track_grow, c.track_iou, c.track_gap_keyframes, &owner);
  Taught out;
  std::vector<int> id_of(all.size(), -1);
  for (std::size_t t = 0; t < all.size(); ++t) {
    if (int(all[t].boxes.size()) < c.min_track_keyframes) continue;
    id_of[t] = int(out.tracks.objects.size());
    TaughtObject o;
    o.id = id_of[t];
    o.class_id = all[t].class_id;
    o.class_name = all[t].class_name;
    o.first = all[t].boxes.front().first;
    o.last = all[t].boxes.back().first;
    o.keyframes = int(all[t].boxes.size());
    const auto& mid = all[t].boxes[all[t].boxes.size() / 2];
    o.keyframe = mid.first;
    o.box = mid.second;
    out.tracks.objects.push_back(std::move(o));
    out.boxes.push_back(std::move(all[t].boxes));
  }
  out.tracks.object_of.resize(route.size());
  for (std::size_t k = 0; k < route.size(); ++k)
    for (int t : owner[k]) out.tracks.object_of[k].push_back(id_of[t]);
  return out;
}

// The object's boxes at keyframes k - slack .. k + slack, else its one nearest to k.
std::vector<const Box*> boxes_near(const std::vector<std::pair<int, Box>>& boxes, int k, int slack) {
  auto it = std::lower_bound(boxes.begin(), boxes.end(), k - slack, [](const auto& b, int v) { return b.first < v; });
  std::vector<const Box*> out;
  for (auto j = it; j != boxes.end() && j->first <= k + slack; ++j) out.push_back(&j->second);
  if (!out.empty()) return out;
  if (it == boxes.end()) return {&boxes.back().second};
  if (it == boxes.begin()) return {&it->second};
  const auto prev = std::prev(it);
  return {(k - prev->first <= it->first - k) ? &prev->second : &it->second};
}

// How a detection sits against a taught box: centre offset (pixels, after `shift`), in taught
// box sizes, and the size ratio (repeat / taught).
struct Offset {
  double dx_px = 0, dy_px = 0;  // before the shift
  double ox = 0, oy = 0;        // in box sizes, after the shift
  double scale = 1;
};

Offset offset_of(const Box& taught, const Box& seen, double shift_x, double shift_y, double min_box) {
  Offset o;
  o.dx_px = seen.center_x() - taught.center_x();
  o.dy_px = seen.center_y() - taught.center_y();
  const double w = std::max<double>(taught.width(), min_box), h = std::max<double>(taught.height(), min_box);
  o.ox = (o.dx_px - shift_x) / w;
  o.oy = (o.dy_px - shift_y) / h;
  const double a_t = std::max(w * h, 1.0);
  const double a_s =
      std::max<double>(std::max<double>(seen.width(), min_box) * std::max<double>(seen.height(), min_box), 1.0);
  o.scale = std::sqrt(a_s / a_t);
  return o;
}

double size_factor(double scale) { return scale >= 1 ? scale : 1 / scale; }

bool near(const Offset& o, const Box& taught, double image_w, const ChangeReport::Config& c) {
  const double w = std::max<double>(taught.width(), c.min_box_px), h = std::max<double>(taught.height(), c.min_box_px);
  return std::abs(o.ox * w) <= c.near_offset * w + c.near_image * image_w &&
         std::abs(o.oy * h) <= c.near_offset * h + c.near_image * image_w && size_factor(o.scale) <= c.near_scale;
}

bool at_place(const Offset& o, const ChangeReport::Config& c) {
  return std::max(std::abs(o.ox), std::abs(o.oy)) <= c.place_offset && size_factor(o.scale) <= c.place_scale;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Assigned {
  int object, det;
  Offset offset;
};

// One-to-one pairs of expected objects and detections of their class near them, nearest first.
std::vector<Assigned> assign(const std::vector<int>& expected, const std::vector<std::vector<const Box*>>& taught_boxes,
                             const std::vector<TaughtObject>& objects, const std::vector<Detection>& dets,
                             double shift_x, double shift_y, double image_w, const ChangeReport::Config& c) {
  struct Cand {
    double cost;
    int e, d;
    Offset off;
  };
  std::vector<Cand> cands;
  for (int e = 0; e < int(expected.size()); ++e)
    for (int d = 0; d < int(dets.size()); ++d) {
      if (dets[d].class_id != objects[expected[e]].class_id) continue;
      // The taught box it sits best against: the matched keyframe wobbles by a few.
      std::optional<Cand> best;
      for (const Box* box : taught_boxes[e]) {
        const Offset off = offset_of(*box, dets[d].box, shift_x, shift_y, c.min_box_px);
        if (!near(off, *box, image_w, c)) continue;
        const double cost = std::hypot(off.ox, off.oy) + std::abs(std::log(off.scale));
        if (!best || cost < best->cost) best = Cand{cost, e, d, off};
      }
      if (best) cands.push_back(*best);
    }
  std::stable_sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.cost < b.cost; });
  std::vector<char> e_used(expected.size(), 0), d_used(dets.size(), 0);
  std::vector<Assigned> out;
  for (const Cand& k : cands)
    if (!e_used[k.e] && !d_used[k.d]) {
      e_used[k.e] = d_used[k.d] = 1;
      out.push_back({k.e, k.d, k.off});
    }
  return out;
}

}  // namespace

TaughtTracks taught_tracks(const Route& route, const ChangeReport::Config& config) {
  return build_taught(route, config).tracks;
}

ChangeReport change_report(const Route& route, const std::vector<ChangeTick>& ticks, const ChangeReport::Config& c) {
  Taught taught = build_taught(route, c);
  ChangeReport report;
  report.keyframes = int(route.size());
  report.objects = std::move(taught.tracks.objects);
  const int n = report.keyframes;
  const double image_w = route.camera.width_px;
  // Per object, its sightings' offsets (box sizes, after the shift) and size ratios.
  std::vector<std::vector<double>> seen_ox(report.objects.size()), seen_oy(report.objects.size()),
      seen_scale(report.objects.size());

  // Objects whose span, widened by `widen`, holds keyframe k.
  const auto objects_near = [&](int k, int widen) {
    std::vector<int> ids;
    for (const TaughtObject& o : report.objects)
      if (o.first - widen <= k && k <= o.last + widen) ids.push_back(o.id);
    return ids;
  };

  std::vector<std::vector<const Detection*>> unexplained;  // per tick read, for the new objects
  std::vector<int> tick_keyframe;
  for (const ChangeTick& tick : ticks) {
    const int k = tick.keyframe.value;
    if (k < 0 || k >= n) {
      ++report.ignored_ticks;
      continue;
    }
    const Keyframe& kf = route.keyframes[k];
    const bool other_height = c.max_altitude_diff_m > 0 && tick.altitude_m && kf.altitude_m &&
                              std::abs(*tick.altitude_m - *kf.altitude_m) > c.max_altitude_diff_m;
    if (other_height ||
        (c.max_heading_diff_deg > 0 && !faces_within(tick.heading_rad, kf.heading_rad, c.max_heading_diff_deg))) {
      ++report.unlike_ticks;
      continue;
    }
    ++report.ticks;
    const std::vector<int> expected = objects_near(k, c.keyframe_slack);
    std::vector<std::vector<const Box*>> boxes;
    for (int id : expected) boxes.push_back(boxes_near(taught.boxes[id], k, c.keyframe_slack));
    std::vector<Assigned> pairs = assign(expected, boxes, report.objects, tick.detections, 0, 0, image_w, c);
    if (c.shift_min_pairs > 0 && int(pairs.size()) >= c.shift_min_pairs) {
      std::vector<double> xs, ys;
      for (const Assigned& a : pairs) {
        xs.push_back(a.offset.dx_px);
        ys.push_back(a.offset.dy_px);
      }
      pairs = assign(expected, boxes, report.objects, tick.detections, median(xs), median(ys), image_w, c);
    }
    std::vector<char> explained(tick.detections.size(), 0);
    for (int id : expected) ++report.objects[id].expected;
    for (const Assigned& a : pairs) {
      TaughtObject& o = report.objects[expected[a.object]];
      explained[a.det] = 1;
      ++(at_place(a.offset, c) ? o.as_taught : o.displaced);
      seen_ox[o.id].push_back(a.offset.ox);
      seen_oy[o.id].push_back(a.offset.oy);
      seen_scale[o.id].push_back(a.offset.scale);
    }
    // A detection near a box of its class a little further along or back is no new object.
    const std::vector<int> around = objects_near(k, c.new_window_keyframes);
    std::vector<const Detection*> left;
    for (std::size_t d = 0; d < tick.detections.size(); ++d) {
      if (explained[d]) continue;
      const Detection& det = tick.detections[d];
      bool known = false;
      for (int id : around) {
        if (report.objects[id].class_id != det.class_id) continue;
        const auto& boxes = taught.boxes[id];
        auto it = std::lower_bound(boxes.begin(), boxes.end(), k - c.new_window_keyframes,
                                   [](const auto& b, int v) { return b.first < v; });
        for (; it != boxes.end() && it->first <= k + c.new_window_keyframes && !known; ++it)
          known = near(offset_of(it->second, det.box, 0, 0, c.min_box_px), it->second, image_w, c);
        if (known) break;
      }
      if (!known) left.push_back(&det);
    }
    unexplained.push_back(std::move(left));
    tick_keyframe.push_back(k);
  }

  // One sighting's offset is the detector's noise as much as the object's place: the verdict
  // reads the median over all of them.
  for (TaughtObject& o : report.objects) {
    const int seen = o.as_taught + o.displaced;
    if (seen > 0) {
      Offset m;
      m.ox = median(seen_ox[o.id]);
      m.oy = median(seen_oy[o.id]);
      m.scale = median(seen_scale[o.id]);
      o.offset = std::hypot(m.ox, m.oy);
      o.scale = m.scale;
      o.change = at_place(m, c) ? ObjectChange::as_taught : ObjectChange::displaced;
    }
    if (o.expected < c.min_expected_ticks)
      o.change = ObjectChange::not_viewed;
    else if (seen < c.missing_seen_share * o.expected)
      o.change = ObjectChange::missing;
  }

  for (const Track& t : follow(unexplained, c.track_grow, c.track_iou, c.track_gap_keyframes, nullptr)) {
    if (int(t.boxes.size()) < c.min_new_ticks) continue;
    NewObject o;
    o.class_id = t.class_id;
    o.class_name = t.class_name;
    o.ticks = int(t.boxes.size());
    o.box = t.boxes.front().second;
    o.first = n;
    o.last = -1;
    for (const auto& [tick, box] : t.boxes) {
      o.first = std::min(o.first, tick_keyframe[tick]);
      o.last = std::max(o.last, tick_keyframe[tick]);
    }
    report.new_objects.push_back(std::move(o));
  }
  std::stable_sort(report.new_objects.begin(), report.new_objects.end(),
                   [](const NewObject& a, const NewObject& b) { return a.first < b.first; });

  const int size = std::max(1, c.stretch_keyframes);
  for (int first = 0; first < n; first += size) {
    ChangeStretch s;
    s.first = first;
    s.last = std::min(n, first + size) - 1;
    report.stretches.push_back(s);
  }
  for (int k : tick_keyframe) ++report.stretches[k / size].ticks;
  for (std::size_t id = 0; id < report.objects.size(); ++id) {
    const TaughtObject& o = report.objects[id];
    int last_stretch = -1;
    for (const auto& [kf, box] : taught.boxes[id]) {
      const int s = kf / size;
      if (s == last_stretch) continue;
      last_stretch = s;
      ChangeStretch& st = report.stretches[s];
      st.objects.push_back(o.id);
      switch (o.change) {
        case ObjectChange::as_taught:
          ++st.as_taught;
          break;
        case ObjectChange::displaced:
          ++st.displaced;
          break;
        case ObjectChange::missing:
          ++st.missing;
          break;
        case ObjectChange::not_viewed:
          ++st.not_viewed;
          break;
      }
    }
  }
  for (const NewObject& o : report.new_objects)
    for (int s = o.first / size; s <= o.last / size; ++s) ++report.stretches[s].new_objects;
  return report;
}

ChangeHistory change_history(const Route& route, const std::vector<ChangeReport>& reports,
                             const ChangeReport::Config& report_config, const ChangeHistory::Config& c) {
  const Taught taught = build_taught(route, report_config);
  const std::vector<TaughtObject>& objects = taught.tracks.objects;
  ChangeHistory h;
  h.repeats = int(reports.size());
  for (const TaughtObject& o : objects)
    h.objects.push_back({o.id, o.class_name, o.first, o.last, 0, 0, 0, 0, false, {}});
  for (const ChangeReport& r : reports) {
    if (r.keyframes != int(route.size()) || r.objects.size() != objects.size())
      throw std::invalid_argument("change_history: a report of another route (" + std::to_string(r.keyframes) +
                                  " keyframes, " + std::to_string(r.objects.size()) + " objects; the route has " +
                                  std::to_string(route.size()) + " and " + std::to_string(objects.size()) + ")");
    for (std::size_t i = 0; i < objects.size(); ++i) {
      ChangeHistory::Object& o = h.objects[i];
      switch (r.objects[i].change) {
        case ObjectChange::as_taught:
          ++o.viewed, ++o.as_taught;
          break;
        case ObjectChange::displaced:
          ++o.viewed, ++o.displaced;
          break;
        case ObjectChange::missing:
          ++o.viewed, ++o.missing;
          break;
        case ObjectChange::not_viewed:
          break;
      }
    }
  }
  const int size = std::max(1, report_config.stretch_keyframes);
  const int stretches = (int(route.size()) + size - 1) / size;
  std::vector<int> boxes_in(stretches, 0);  // taught boxes per stretch
  for (const auto& b : taught.boxes)
    for (const auto& [kf, box] : b) ++boxes_in[kf / size];
  for (ChangeHistory::Object& o : h.objects) {
    o.flagged = o.missing >= c.min_missing && o.missing >= c.missing_share * o.viewed;
    if (!o.flagged) continue;
    h.flagged.push_back(o.id);
    std::vector<int> mine(stretches, 0);
    for (const auto& [kf, box] : taught.boxes[o.id]) ++mine[kf / size];
    for (int s = 0; s < stretches; ++s) {
      if (mine[s] == 0) continue;
      const double share = double(mine[s]) / boxes_in[s];
      if (share >= c.reliance_share)
        o.relied_on_by.push_back({s, s * size, std::min(int(route.size()), (s + 1) * size) - 1, share});
    }
  }
  return h;
}

namespace {

// Each field once, with the values it may take; saving and loading both walk this list.
const auto fields = [](auto& c, auto&& f) {
  f("stretch_keyframes", c.stretch_keyframes, Range::within(1, 1000000));
  f("track_grow", c.track_grow, Range::within(1, 10));
  f("track_iou", c.track_iou, Range::above(0, 1));
  f("track_gap_keyframes", c.track_gap_keyframes, Range::within(0, 1000));
  f("min_track_keyframes", c.min_track_keyframes, Range::within(1, 100000));
  f("keyframe_slack", c.keyframe_slack, Range::within(0, 1000));
  f("place_offset", c.place_offset, Range::above(0, 100));
  f("place_scale", c.place_scale, Range::within(1, 100));
  f("near_offset", c.near_offset, Range::at_least(0));
  f("near_image", c.near_image, Range::within(0, 1));
  f("near_scale", c.near_scale, Range::within(1, 100));
  f("min_box_px", c.min_box_px, Range::at_least(0));
  f("shift_min_pairs", c.shift_min_pairs, Range::within(0, 1000));
  f("min_expected_ticks", c.min_expected_ticks, Range::within(1, 1000000));
  f("missing_seen_share", c.missing_seen_share, Range::within(0, 1));
  f("min_new_ticks", c.min_new_ticks, Range::within(1, 1000000));
  f("new_window_keyframes", c.new_window_keyframes, Range::within(0, 100000));
  f("max_altitude_diff_m", c.max_altitude_diff_m, Range::at_least(0));
  f("max_heading_diff_deg", c.max_heading_diff_deg, Range::within(0, 180));
};

json box_json(const Box& b) { return json::array({b.x1, b.y1, b.x2, b.y2}); }

}  // namespace

ChangeReport::Config change_config_from_json(const json& j, const std::string& origin) {
  ChangeReport::Config c;
  const JsonReader r(j, {}, origin);
  detail::read_fields(r, c, fields);
  r.check(c.place_scale <= c.near_scale, "place_scale", "must be at most near_scale");
  return c;
}

json to_json(const ChangeReport::Config& config) { return detail::fields_json(config, fields); }

json to_json(const ChangeReport& r) {
  json objects = json::array(), fresh = json::array(), stretches = json::array();
  for (const TaughtObject& o : r.objects)
    objects.push_back({{"id", o.id},
                       {"class", o.class_name},
                       {"class_id", o.class_id},
                       {"keyframes", {o.first, o.last}},
                       {"seen_in_keyframes", o.keyframes},
                       {"keyframe", o.keyframe},
                       {"box", box_json(o.box)},
                       {"change", to_string(o.change)},
                       {"expected", o.expected},
                       {"as_taught", o.as_taught},
                       {"displaced", o.displaced},
                       {"offset", o.offset},
                       {"scale", o.scale}});
  for (const NewObject& o : r.new_objects)
    fresh.push_back({{"class", o.class_name},
                     {"class_id", o.class_id},
                     {"keyframes", {o.first, o.last}},
                     {"ticks", o.ticks},
                     {"box", box_json(o.box)}});
  for (const ChangeStretch& s : r.stretches)
    stretches.push_back({{"keyframes", {s.first, s.last}},
                         {"ticks", s.ticks},
                         {"as_taught", s.as_taught},
                         {"displaced", s.displaced},
                         {"missing", s.missing},
                         {"not_viewed", s.not_viewed},
                         {"new", s.new_objects},
                         {"objects", s.objects}});
  return {{"keyframes", r.keyframes},
          {"ticks", r.ticks},
          {"ignored_ticks", r.ignored_ticks},
          {"unlike_ticks", r.unlike_ticks},
          {"counts",
           {{"as_taught", r.count(ObjectChange::as_taught)},
            {"displaced", r.count(ObjectChange::displaced)},
            {"missing", r.count(ObjectChange::missing)},
            {"not_viewed", r.count(ObjectChange::not_viewed)},
            {"new", r.new_objects.size()}}},
          {"objects", objects},
          {"new_objects", fresh},
          {"stretches", stretches}};
}

json to_json(const ChangeHistory& h) {
  json objects = json::array();
  for (const ChangeHistory::Object& o : h.objects) {
    json relied = json::array();
    for (const ChangeHistory::Reliance& r : o.relied_on_by)
      relied.push_back({{"stretch", r.stretch}, {"keyframes", {r.first, r.last}}, {"share", r.share}});
    objects.push_back({{"id", o.id},
                       {"class", o.class_name},
                       {"keyframes", {o.first, o.last}},
                       {"viewed", o.viewed},
                       {"missing", o.missing},
                       {"displaced", o.displaced},
                       {"as_taught", o.as_taught},
                       {"flagged", o.flagged},
                       {"relied_on_by", relied}});
  }
  return {{"repeats", h.repeats}, {"flagged", h.flagged}, {"objects", objects}};
}

}  // namespace semvtr
