#include "change_truth.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "semvtr/drone/simulator.hpp"

namespace semvtr::app {

using nlohmann::json;

std::map<std::string, TrueChange> true_changes(const World& teach, const World& repeat) {
  std::map<std::string, TrueChange> out;
  for (const WorldObject& t : teach.objects) {
    out[t.id] = TrueChange::removed;
    for (const WorldObject& r : repeat.objects) {
      if (r.id != t.id) continue;
      const bool moved = std::hypot(r.position.x - t.position.x, r.position.y - t.position.y) > 0.01 ||
                         std::abs(r.position.z - t.position.z) > 0.01 || std::abs(r.yaw_deg - t.yaw_deg) > 1.0;
      out[t.id] = moved ? TrueChange::moved : TrueChange::unchanged;
    }
  }
  return out;
}

std::vector<std::string> identify_objects(const Route& route, const World& teach, const ChangeReport::Config& config,
                                          double min_iou) {
  const TaughtTracks tracks = taught_tracks(route, config);
  Simulator sim(teach, 0);
  // Per taught object, per world object: summed IoU, and the boxes compared.
  std::vector<std::vector<double>> iou(tracks.objects.size(), std::vector<double>(teach.objects.size(), 0));
  std::vector<int> boxes(tracks.objects.size(), 0);
  for (std::size_t k = 0; k < route.size(); ++k) {
    const Keyframe& kf = route.keyframes[k];
    if (!kf.T_world_body) continue;
    sim.set_pose(*kf.T_world_body);
    for (std::size_t i = 0; i < kf.scene.objects.size(); ++i) {
      const int id = tracks.object_of[k][i];
      if (id < 0) continue;
      ++boxes[id];
      const Detection& d = kf.scene.objects[i];
      for (std::size_t w = 0; w < teach.objects.size(); ++w) {
        if (teach.objects[w].class_id != d.class_id) continue;
        const ObjectView v = sim.view_of(teach.objects[w]);
        if (v.visible_fraction > 0) iou[id][w] += grown_iou(v.box, d.box, 1.0f);
      }
    }
  }
  std::vector<std::string> out(tracks.objects.size());
  for (std::size_t id = 0; id < out.size(); ++id) {
    if (boxes[id] == 0) continue;
    std::size_t best = 0;
    for (std::size_t w = 1; w < teach.objects.size(); ++w)
      if (iou[id][w] > iou[id][best]) best = w;
    if (!teach.objects.empty() && iou[id][best] / boxes[id] >= min_iou) out[id] = teach.objects[best].id;
  }
  return out;
}

namespace {

void count(ChangeScore& s, bool predicted, bool truth) {
  if (predicted && truth)
    ++s.tp;
  else if (predicted)
    ++s.fp;
  else if (truth)
    ++s.fn;
}

const char* name(TrueChange c) {
  switch (c) {
    case TrueChange::unchanged:
      return "unchanged";
    case TrueChange::moved:
      return "moved";
    case TrueChange::removed:
      return "removed";
  }
  return "unchanged";
}

}  // namespace

ChangeTruthScore score_changes(const std::vector<ChangeReport>& reports, const ChangeHistory& history,
                               const std::vector<std::string>& identity,
                               const std::map<std::string, TrueChange>& truth) {
  ChangeTruthScore score;
  score.repeats = int(reports.size());
  for (std::size_t r = 0; r < reports.size(); ++r) {
    const ChangeReport& report = reports[r];
    score.new_objects += int(report.new_objects.size());
    // The verdict per world object: that of its viewed taught objects with the most expected ticks.
    std::map<std::string, std::pair<int, ObjectChange>> verdict;
    for (const TaughtObject& o : report.objects) {
      if (o.change == ObjectChange::not_viewed || std::size_t(o.id) >= identity.size() || identity[o.id].empty())
        continue;
      auto [it, fresh] = verdict.try_emplace(identity[o.id], o.expected, o.change);
      if (!fresh && o.expected > it->second.first) it->second = {o.expected, o.change};
    }
    for (const auto& [id, v] : verdict) {
      const auto t = truth.find(id);
      const TrueChange is = t == truth.end() ? TrueChange::unchanged : t->second;
      const ObjectChange said = v.second;
      ++score.viewed;
      count(score.moved, said == ObjectChange::displaced, is == TrueChange::moved);
      count(score.removed, said == ObjectChange::missing, is == TrueChange::removed);
      count(score.changed, said == ObjectChange::displaced || said == ObjectChange::missing,
            is != TrueChange::unchanged);
      score.objects.push_back({{"repeat", r}, {"object", id}, {"truth", name(is)}, {"report", to_string(said)}});
    }
  }
  // The history: a world object is flagged when one of its taught objects is.
  std::map<std::string, bool> flagged;
  for (const ChangeHistory::Object& o : history.objects) {
    if (std::size_t(o.id) >= identity.size() || identity[o.id].empty() || o.viewed == 0) continue;
    flagged[identity[o.id]] = flagged[identity[o.id]] || o.flagged;
  }
  for (const auto& [id, f] : flagged) {
    const auto t = truth.find(id);
    count(score.flagged, f, t != truth.end() && t->second == TrueChange::removed);
  }
  return score;
}

json to_json(const ChangeTruthScore& s) {
  const auto one = [](const ChangeScore& c) {
    return json{{"tp", c.tp}, {"fp", c.fp}, {"fn", c.fn}, {"precision", c.precision()}, {"recall", c.recall()}};
  };
  return {{"repeats", s.repeats},      {"viewed", s.viewed},        {"new_objects", s.new_objects},
          {"moved", one(s.moved)},     {"removed", one(s.removed)}, {"changed", one(s.changed)},
          {"flagged", one(s.flagged)}, {"objects", s.objects}};
}

}  // namespace semvtr::app
