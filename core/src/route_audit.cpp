#include "semvtr/core/route_audit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <utility>

#include <nlohmann/json.hpp>

#include "detail/config_fields.hpp"
#include "detail/scene_index.hpp"
#include "semvtr/core/json_reader.hpp"
#include "semvtr/core/mission.hpp"

namespace semvtr {

using nlohmann::json;

std::string_view to_string(AuditSeverity s) {
  switch (s) {
    case AuditSeverity::info:
      return "info";
    case AuditSeverity::warning:
      return "warning";
    case AuditSeverity::severe:
      return "severe";
  }
  return "?";
}

std::string_view to_string(AuditFindingKind k) {
  switch (k) {
    case AuditFindingKind::blind:
      return "blind";
    case AuditFindingKind::few_objects:
      return "few_objects";
    case AuditFindingKind::look_alike:
      return "look_alike";
  }
  return "?";
}

std::optional<AuditSeverity> RouteAudit::worst() const {
  std::optional<AuditSeverity> w;
  for (const auto& f : findings)
    if (!w || f.severity > *w) w = f.severity;
  return w;
}

namespace {

// Each field once, with the values it may take; saving and loading both walk this list.
const auto fields = [](auto& c, auto&& f) {
  f("min_separation_keyframes", c.min_separation_keyframes, Range::within(1, 1000000));
  f("info_ratio", c.info_ratio, Range::above(0, 100));
  f("severe_ratio", c.severe_ratio, Range::above(0, 100));
  f("merge_gap_keyframes", c.merge_gap_keyframes, Range::within(0, 1000000));
  f("min_stretch_keyframes", c.min_stretch_keyframes, Range::within(1, 1000000));
  f("few_objects", c.few_objects, Range::within(1, 1000));
  f("few_min_keyframes", c.few_min_keyframes, Range::within(1, 1000000));
  f("few_severe_keyframes", c.few_severe_keyframes, Range::within(1, 1000000));
  f("blind_severe_s", c.blind_severe_s, Range::at_least(0));
  f("full_resolution_keyframes", c.full_resolution_keyframes, Range::within(1, 1000000));
  f("matrix_cells", c.matrix_cells, Range::within(1, 2000).because("the picture's cells per side"));
};

std::string range_text(int first, int last) {
  return first == last ? std::to_string(first) : std::to_string(first) + "-" + std::to_string(last);
}

std::string fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Runs of flagged keyframes (level >= 0) with gaps of at most `gap` unflagged ones.
std::vector<std::pair<int, int>> runs(const std::vector<int>& level, int gap) {
  std::vector<std::pair<int, int>> out;
  for (int k = 0; k < static_cast<int>(level.size()); ++k) {
    if (level[static_cast<std::size_t>(k)] < 0) continue;
    if (!out.empty() && k - out.back().second - 1 <= gap)
      out.back().second = k;
    else
      out.emplace_back(k, k);
  }
  return out;
}

// Per keyframe as an observation: the neighbours' and the best far place's velocity-1 line
// scores, with the matcher's cells; fills the picture on the way. A long route is read at every
// stride-th keyframe (rows and columns alike), each sample standing for the stride keyframes from
// it: the far line then samples every stride-th cell of the matcher's line. The neighbours' lines
// are always cell by cell. Memory O(window x keyframes / stride), time O((keyframes / stride)^2).
void self_similarity(const Route& route, const Config& config, const RouteAudit::Config& audit, RouteAudit& out) {
  const int n = static_cast<int>(route.size());
  const int window = std::max(1, config.matcher.window);
  const double gate = config.matcher.max_heading_difference_deg;
  const int stride = std::max(1, (n + audit.full_resolution_keyframes - 1) / audit.full_resolution_keyframes);
  Route samples;
  samples.camera = route.camera;
  for (int k = 0; k < n; k += stride) samples.keyframes.push_back(route.keyframes[static_cast<std::size_t>(k)]);
  const int m_rows = static_cast<int>(samples.size());
  const int sample_window = std::max(1, (window + stride - 1) / stride);
  const int separation = (audit.min_separation_keyframes + stride - 1) / stride;
  const detail::SceneIndex whole(route, config.similarity, config.matcher.cell_floor);
  const detail::SceneIndex sampled(samples, config.similarity, config.matcher.cell_floor);

  SelfSimilarity& m = out.matrix;
  m.keyframes = n;
  m.bin = std::max({1, stride, (n + audit.matrix_cells - 1) / audit.matrix_cells});
  m.cells = (n + m.bin - 1) / m.bin;
  m.values.assign(static_cast<std::size_t>(m.cells) * static_cast<std::size_t>(m.cells), 0.0f);
  out.neighbour_score.assign(static_cast<std::size_t>(n), 0.0f);
  out.far_score.assign(static_cast<std::size_t>(n), 0.0f);
  out.far_keyframe.assign(static_cast<std::size_t>(n), -1);

  std::deque<detail::SparseColumn> columns;  // newest first: columns[t] is sample b - t's
  std::vector<float> line(static_cast<std::size_t>(m_rows));
  for (int b = 0; b < m_rows; ++b) {
    const int j = b * stride;
    const Keyframe& kf = samples.keyframes[static_cast<std::size_t>(b)];
    columns.push_front(sampled.score(kf.scene, 0, m_rows, kf.heading_rad, gate));
    if (static_cast<int>(columns.size()) > sample_window) columns.pop_back();
    const auto& col = columns.front();
    for (std::size_t e = 0; e < col.index.size(); ++e) {
      float& cell =
          m.values[static_cast<std::size_t>(col.index[e] * stride / m.bin) * static_cast<std::size_t>(m.cells) +
                   static_cast<std::size_t>(j / m.bin)];
      cell = std::max(cell, col.score[e]);
    }
    // line[a]: the sum along the line ending at (a, b), whose cell t back is (a - t, b - t).
    std::fill(line.begin(), line.end(), 0.0f);
    for (int t = 0; t < static_cast<int>(columns.size()); ++t) {
      const auto& c = columns[static_cast<std::size_t>(t)];
      for (std::size_t e = 0; e < c.index.size(); ++e) {
        const int a = c.index[e] + t;
        if (a < m_rows) line[static_cast<std::size_t>(a)] += c.score[e];
      }
    }
    const float terms = static_cast<float>(columns.size());
    float far = 0;
    int at = -1;
    for (int a = 0; a < m_rows; ++a) {
      if (std::abs(a - b) < separation) continue;
      const float v = line[static_cast<std::size_t>(a)] / terms;
      if (v > far) far = v, at = a * stride;
    }
    // The neighbours' lines, (j -+ 1 - t, j - t), each observation scored on its three rows.
    float before = 0, after = 0;
    const int near_terms = std::min(window, j + 1);
    for (int t = 0; t < near_terms; ++t) {
      const int q = j - t;
      const Keyframe& o = route.keyframes[static_cast<std::size_t>(q)];
      const auto c = whole.score(o.scene, q - 1, q + 2, o.heading_rad, gate);
      before += c.at(q - 1), after += c.at(q + 1);
    }
    const float near = std::max(j > 0 ? before : 0.0f, j + 1 < n ? after : 0.0f) / static_cast<float>(near_terms);
    for (int k = j; k < std::min(n, j + stride); ++k) {
      out.neighbour_score[static_cast<std::size_t>(k)] = near;
      out.far_score[static_cast<std::size_t>(k)] = far;
      out.far_keyframe[static_cast<std::size_t>(k)] = at < 0 ? -1 : std::min(n - 1, at + (k - j));
    }
  }
}

// The severity a run earns: the highest reached by at least `needed` of its keyframes.
int run_severity(const std::vector<int>& level, std::pair<int, int> run, int needed) {
  for (int s = 2; s >= 0; --s) {
    int count = 0;
    for (int k = run.first; k <= run.second; ++k) count += level[static_cast<std::size_t>(k)] >= s;
    if (count >= needed) return s;
  }
  return -1;
}

void look_alikes(const Config& config, const RouteAudit::Config& audit, RouteAudit& out) {
  const int n = static_cast<int>(out.far_score.size());
  const double margin_ratio = config.matcher.min_margin > 0 ? 1.0 / config.matcher.min_margin : 0.0;
  const double warning_ratio = std::min(audit.severe_ratio, std::max(audit.info_ratio, margin_ratio));
  std::vector<int> level(static_cast<std::size_t>(n), -1);
  for (int j = 0; j < n; ++j) {
    const double far = out.far_score[static_cast<std::size_t>(j)];
    const double near = out.neighbour_score[static_cast<std::size_t>(j)];
    if (far <= 0 || far < config.matcher.min_score) continue;  // the matcher fixes nowhere on it
    // far >= ratio * near, written so that near == 0 reads as an infinite ratio.
    if (far >= audit.severe_ratio * near)
      level[static_cast<std::size_t>(j)] = 2;
    else if (far >= warning_ratio * near)
      level[static_cast<std::size_t>(j)] = 1;
    else if (far >= audit.info_ratio * near)
      level[static_cast<std::size_t>(j)] = 0;
  }
  for (const auto& run : runs(level, audit.merge_gap_keyframes)) {
    const int s = run_severity(level, run, audit.min_stretch_keyframes);
    if (s < 0) continue;
    AuditFinding f;
    f.kind = AuditFindingKind::look_alike;
    f.severity = static_cast<AuditSeverity>(s);
    f.first = run.first, f.last = run.second;
    f.like_first = std::numeric_limits<int>::max();
    for (int k = run.first; k <= run.second; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      if (level[kk] < s) continue;
      f.like_first = std::min(f.like_first, out.far_keyframe[kk]);
      f.like_last = std::max(f.like_last, out.far_keyframe[kk]);
      if (out.far_score[kk] > f.score) f.score = out.far_score[kk], f.reference = out.neighbour_score[kk];
    }
    const std::string here = range_text(f.first, f.last), there = range_text(f.like_first, f.like_last);
    f.what = "keyframes " + here + " score like keyframes " + there + " (line score " + fixed(f.score, 2) +
             " against " + fixed(f.reference, 2) + " for their own neighbours)";
    if (f.severity == AuditSeverity::severe)
      f.action = "add a landmark at keyframes " + here + " or " + there +
                 " so that the two places look different: a repeat may fix on the wrong one";
    else if (f.severity == AuditSeverity::warning)
      f.action = "slow down through keyframes " + here + " (the matcher needs more observations to tell them from " +
                 there + ") or add a landmark there";
    else
      f.action = "nothing needed now; a changed scene could make them alike: a landmark there helps";
    out.findings.push_back(std::move(f));
  }
}

void few_objects(const Route& route, const Config& config, const RouteAudit::Config& audit, RouteAudit& out) {
  const int n = static_cast<int>(route.size());
  const int lone_below = std::max(1, config.matcher.relocalize_min_objects);
  std::vector<int> level(static_cast<std::size_t>(n), -1);
  for (int k = 0; k < n; ++k)
    if (static_cast<int>(route.keyframes[static_cast<std::size_t>(k)].scene.objects.size()) < audit.few_objects)
      level[static_cast<std::size_t>(k)] = 0;
  for (const auto& [first, last] : runs(level, audit.merge_gap_keyframes)) {
    const int length = last - first + 1;
    if (length < audit.few_min_keyframes) continue;
    int objects = 0, lone = 0;
    for (int k = first; k <= last; ++k) {
      const int c = static_cast<int>(route.keyframes[static_cast<std::size_t>(k)].scene.objects.size());
      objects += c, lone += c < lone_below;
    }
    if (objects >= audit.few_objects * length) continue;  // joined across richer keyframes: not few on average
    AuditFinding f;
    f.kind = AuditFindingKind::few_objects;
    f.first = first, f.last = last;
    f.score = static_cast<double>(objects) / length;
    f.reference = audit.few_objects;
    const bool mostly_lone = 2 * lone > length;
    f.severity = !mostly_lone                           ? AuditSeverity::info
                 : length >= audit.few_severe_keyframes ? AuditSeverity::severe
                                                        : AuditSeverity::warning;
    f.what = "keyframes " + range_text(first, last) + " see " + fixed(f.score, 1) + " objects on average (fewer than " +
             std::to_string(audit.few_objects) + ")";
    f.action = "teach past more objects here, or add a landmark";
    if (mostly_lone)
      f.action += ": a repeat lost here cannot relocalize from fewer than " + std::to_string(lone_below) + " objects";
    out.findings.push_back(std::move(f));
  }
}

void blind(const Route& route, const Config& config, const RouteAudit::Config& audit, RouteAudit& out) {
  const int n = static_cast<int>(route.size());
  for (const BlindStretch& b : blind_stretches(route, config.mission)) {
    AuditFinding f;
    f.kind = AuditFindingKind::blind;
    f.first = b.after.value, f.last = std::min(b.after.value + 1, n - 1);
    f.score = b.to_s - b.from_s;
    f.reference = config.mission.blind_min_s;
    f.severity = f.score >= audit.blind_severe_s ? AuditSeverity::severe : AuditSeverity::warning;
    f.what = "no keyframes for " + fixed(f.score, 1) + " s after keyframe " + std::to_string(f.first) +
             ": the detector saw too little";
    f.action = "teach this stretch past more objects, or add a landmark: a repeat has nothing to follow here";
    out.findings.push_back(std::move(f));
  }
}

}  // namespace

RouteAudit audit_route(const Route& route, const Config& config, const RouteAudit::Config& audit) {
  RouteAudit out;
  self_similarity(route, config, audit, out);
  blind(route, config, audit, out);
  few_objects(route, config, audit, out);
  look_alikes(config, audit, out);
  std::stable_sort(out.findings.begin(), out.findings.end(), [](const AuditFinding& a, const AuditFinding& b) {
    return std::pair(a.first, a.kind) < std::pair(b.first, b.kind);
  });
  return out;
}

RouteAudit::Config audit_config_from_json(const json& j, const std::string& origin) {
  RouteAudit::Config c;
  const JsonReader r(j, {}, origin);
  detail::read_fields(r, c, fields);
  r.check(c.info_ratio <= c.severe_ratio, "info_ratio",
          "must be at most severe_ratio (" + fixed(c.severe_ratio, 3) + ")");
  return c;
}

json to_json(const RouteAudit::Config& config) { return detail::fields_json(config, fields); }

json to_json(const RouteAudit& audit) {
  json findings = json::array();
  for (const auto& f : audit.findings) {
    json o = {{"kind", to_string(f.kind)}, {"severity", to_string(f.severity)}, {"keyframes", {f.first, f.last}},
              {"score", f.score},          {"reference", f.reference},          {"what", f.what},
              {"action", f.action}};
    if (f.kind == AuditFindingKind::look_alike) o["like"] = {f.like_first, f.like_last};
    findings.push_back(std::move(o));
  }
  std::vector<int> values(audit.matrix.values.size());
  std::transform(audit.matrix.values.begin(), audit.matrix.values.end(), values.begin(),
                 [](float v) { return static_cast<int>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); });
  const auto rounded = [](const std::vector<float>& v) {
    json a = json::array();
    for (float x : v) a.push_back(std::round(x * 1000.0f) / 1000.0f);
    return a;
  };
  const auto worst = audit.worst();
  return {{"keyframes", audit.matrix.keyframes},
          {"scores",
           {{"neighbour", rounded(audit.neighbour_score)},
            {"far", rounded(audit.far_score)},
            {"far_keyframe", audit.far_keyframe}}},
          {"worst", worst ? json(to_string(*worst)) : json(nullptr)},
          {"findings", std::move(findings)},
          {"matrix",
           {{"keyframes", audit.matrix.keyframes},
            {"bin", audit.matrix.bin},
            {"cells", audit.matrix.cells},
            {"scale", 255},
            {"values", std::move(values)}}}};
}

}  // namespace semvtr
