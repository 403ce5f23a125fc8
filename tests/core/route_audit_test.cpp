#include <catch2/catch.hpp>

#include <numbers>

#include <nlohmann/json.hpp>

#include "semvtr/core/json_reader.hpp"
#include "semvtr/core/route_audit.hpp"

using namespace semvtr;

namespace {

// A keyframe of three objects (chair, bottle, cup: classes never score against each other),
// each a 10 x 10 box centred at (x, y). Grown by alpha 3 a box spans 30 px, so keyframes 40 px
// apart score 0, and two keyframes dx apart score the Dice of their grown boxes, 1 - dx / 30.
Keyframe at(float x, float y, int objects = 3, double t = 0) {
  Keyframe kf;
  kf.timestamp_s = t;
  const int classes[] = {56, 39, 41};
  for (int o = 0; o < objects; ++o)
    kf.scene.objects.push_back({classes[o], "object", {x - 5, y - 5, x + 5, y + 5}, 0.9f});
  return kf;
}

// Keyframe k on its own cell of a 40 px grid (20 a row): every keyframe unlike every other.
Keyframe distinct(int k, int objects = 3) {
  const int column = k % 20, row = k / 20;
  return at(20.0f + 40.0f * static_cast<float>(column), 20.0f + 40.0f * static_cast<float>(row), objects, 0.18 * k);
}

Route distinct_route(int n) {
  Route r;
  r.camera = {856, 480};
  for (int k = 0; k < n; ++k) r.keyframes.push_back(distinct(k));
  return r;
}

// The matcher's cells one observation long: a line is one cell, so the numbers are the cells'.
Config one_cell_lines() {
  Config c;
  c.matcher.window = 1;
  return c;
}

std::vector<AuditFinding> of_kind(const RouteAudit& a, AuditFindingKind kind) {
  std::vector<AuditFinding> out;
  for (const auto& f : a.findings)
    if (f.kind == kind) out.push_back(f);
  return out;
}

// The look-alike finding covering keyframe k.
std::optional<AuditFinding> look_alike_at(const RouteAudit& a, int k) {
  for (const auto& f : of_kind(a, AuditFindingKind::look_alike))
    if (f.first <= k && k <= f.last) return f;
  return std::nullopt;
}

// 100 distinct keyframes but 50-59 seen exactly as 0-9; the two stretches 50 keyframes apart.
Route repeated_stretch() {
  Route r = distinct_route(100);
  for (int t = 0; t < 10; ++t) {
    r.keyframes[static_cast<std::size_t>(50 + t)].scene = r.keyframes[static_cast<std::size_t>(t)].scene;
  }
  return r;
}

RouteAudit::Config separated_by(int keyframes) {
  RouteAudit::Config a;
  a.min_separation_keyframes = keyframes;
  return a;
}

}  // namespace

TEST_CASE("a stretch seen again further on is a severe look-alike of it, both ways", "[audit]") {
  // Cells: (t, 50 + t) = 1 (identical), every other pair 0, so each of 0-9 and 50-59 has a far
  // score of 1 against 0 for its neighbours.
  const RouteAudit a = audit_route(repeated_stretch(), one_cell_lines(), separated_by(20));
  const auto found = of_kind(a, AuditFindingKind::look_alike);
  REQUIRE(found.size() == 2);
  CHECK(found[0].first == 0);
  CHECK(found[0].last == 9);
  CHECK(found[0].like_first == 50);
  CHECK(found[0].like_last == 59);
  CHECK(found[1].first == 50);
  CHECK(found[1].last == 59);
  CHECK(found[1].like_first == 0);
  CHECK(found[1].like_last == 9);
  for (const auto& f : found) {
    CHECK(f.severity == AuditSeverity::severe);
    CHECK(f.score == Approx(1.0));
    CHECK(f.reference == Approx(0.0));
  }
  CHECK(a.severe());
}

TEST_CASE("look-alike lines span the matcher's window, and carry the likeness on past the stretch", "[audit]") {
  // Window 10 (the default): the line ending at (i, j) is the mean of cells (i - t, j - t), t < 10.
  // At j = 50 + t it meets t + 1 identical pairs: (t + 1) / 10, under min_score 0.2 at j = 50.
  // After 59 it still meets the pairs behind: (60 + u, 10 + u) has 9 - u of them, >= 0.2 up
  // to u = 7. Near the route's start a line has j + 1 cells: (t, 50 + t) is 1 for j = t <= 9.
  const RouteAudit a = audit_route(repeated_stretch(), Config{}, separated_by(20));
  CHECK(a.far_score[50] == Approx(0.1));
  CHECK(a.far_score[55] == Approx(0.6));
  CHECK(a.far_score[60] == Approx(0.9));
  CHECK(a.far_keyframe[60] == 10);
  CHECK(a.far_score[5] == Approx(1.0));
  const auto found = of_kind(a, AuditFindingKind::look_alike);
  REQUIRE(found.size() == 2);
  CHECK(found[0].first == 0);
  CHECK(found[0].last == 17);
  CHECK(found[0].like_first == 50);
  CHECK(found[0].like_last == 67);
  CHECK(found[1].first == 51);
  CHECK(found[1].last == 67);
  CHECK(found[1].like_first == 1);
  CHECK(found[1].like_last == 17);
}

TEST_CASE("a route of distinct keyframes has no findings", "[audit]") {
  const RouteAudit a = audit_route(distinct_route(100), Config{}, separated_by(20));
  CHECK(a.findings.empty());
  CHECK_FALSE(a.worst().has_value());
  CHECK(a.far_score[40] == Approx(0.0));
}

TEST_CASE("places nearer than the separation are one place, not look-alikes", "[audit]") {
  // 0-9 and 50-59 alike, 50 apart: a separation of 60 makes them one stretch.
  CHECK(of_kind(audit_route(repeated_stretch(), one_cell_lines(), separated_by(60)), AuditFindingKind::look_alike)
            .empty());
}

TEST_CASE("keyframes taught facing away from each other are not look-alikes", "[audit]") {
  // The matcher's heading gate (70 degrees): the second pass flown the other way scores 0.
  Route r = repeated_stretch();
  for (int k = 0; k < 100; ++k) r.keyframes[static_cast<std::size_t>(k)].heading_rad = k < 30 ? 0.0 : std::numbers::pi;
  CHECK(of_kind(audit_route(r, one_cell_lines(), separated_by(20)), AuditFindingKind::look_alike).empty());
}

TEST_CASE("a look-alike's severity follows its far score against its neighbours'", "[audit]") {
  // Keyframe 10 at P, 11 at P - 6 px (cell 1 - 6/30 = 0.8: the neighbours' score), 70 at
  // P + dx (the far score 1 - dx/30). Ratios: dx 0 -> 1.25 severe (>= 1); dx 7.5 -> 0.75 / 0.8
  // = 0.94 warning (>= 1 / min_margin 1.15 = 0.87); dx 10.5 -> 0.65 / 0.8 = 0.81 info
  // (>= 0.75); dx 15 -> 0.5 / 0.8 = 0.63 nothing.
  const auto audit_with = [](float dx) {
    Route r = distinct_route(100);
    r.keyframes[11].scene = at(500, 300).scene;
    r.keyframes[10].scene = at(506, 300).scene;
    r.keyframes[70].scene = at(506 + dx, 300).scene;
    RouteAudit::Config a = separated_by(20);
    a.min_stretch_keyframes = 1;
    return audit_route(r, one_cell_lines(), a);
  };
  const RouteAudit severe = audit_with(0);
  CHECK(severe.neighbour_score[10] == Approx(0.8));
  CHECK(severe.far_score[10] == Approx(1.0));
  REQUIRE(look_alike_at(severe, 10));
  CHECK(look_alike_at(severe, 10)->severity == AuditSeverity::severe);
  const RouteAudit warning = audit_with(7.5f);
  CHECK(warning.far_score[10] == Approx(0.75));
  REQUIRE(look_alike_at(warning, 10));
  CHECK(look_alike_at(warning, 10)->severity == AuditSeverity::warning);
  CHECK(look_alike_at(warning, 10)->like_first == 70);
  const RouteAudit info = audit_with(10.5f);
  REQUIRE(look_alike_at(info, 10));
  CHECK(look_alike_at(info, 10)->severity == AuditSeverity::info);
  CHECK_FALSE(look_alike_at(audit_with(15), 10));
}

TEST_CASE("a look-alike stretch needs min_stretch_keyframes keyframes at its severity", "[audit]") {
  // Only 50-51 alike (0-1): two keyframes, fewer than the default 3.
  Route r = distinct_route(100);
  for (int t = 0; t < 2; ++t)
    r.keyframes[static_cast<std::size_t>(50 + t)].scene = r.keyframes[static_cast<std::size_t>(t)].scene;
  CHECK(of_kind(audit_route(r, one_cell_lines(), separated_by(20)), AuditFindingKind::look_alike).empty());
}

TEST_CASE("a stretch of keyframes with few objects is reported, graded by lone objects and length", "[audit]") {
  const auto with_few = [](int from, int to, int objects, int few = 2) {
    Route r = distinct_route(200);
    for (int k = from; k <= to; ++k) r.keyframes[static_cast<std::size_t>(k)] = distinct(k, objects);
    RouteAudit::Config a;
    a.few_objects = few;
    return of_kind(audit_route(r, Config{}, a), AuditFindingKind::few_objects);
  };
  // 15 keyframes of one object each: under relocalize_min_objects 2, shorter than 50: warning.
  const auto lone = with_few(20, 34, 1);
  REQUIRE(lone.size() == 1);
  CHECK(lone[0].first == 20);
  CHECK(lone[0].last == 34);
  CHECK(lone[0].score == Approx(1.0));
  CHECK(lone[0].severity == AuditSeverity::warning);
  // Two objects each: few when few_objects is 3, but the matcher can relocalize: info.
  CHECK(with_few(20, 34, 2).empty());
  const auto pairs = with_few(20, 34, 2, 3);
  REQUIRE(pairs.size() == 1);
  CHECK(pairs[0].severity == AuditSeverity::info);
  // 60 keyframes of one object: severe.
  const auto long_lone = with_few(100, 159, 1);
  REQUIRE(long_lone.size() == 1);
  CHECK(long_lone[0].severity == AuditSeverity::severe);
  // 9 keyframes: under few_min_keyframes 10, nothing.
  CHECK(with_few(20, 28, 1).empty());
}

TEST_CASE("a blind stretch of the teach is a warning, severe from blind_severe_s", "[audit]") {
  // Keyframes every 0.18 s, then none for `gap` seconds after keyframe 40.
  const auto with_gap = [](double gap) {
    Route r = distinct_route(100);
    for (std::size_t k = 41; k < r.keyframes.size(); ++k) r.keyframes[k].timestamp_s += gap;
    return of_kind(audit_route(r, Config{}), AuditFindingKind::blind);
  };
  const auto warning = with_gap(5.0);
  REQUIRE(warning.size() == 1);
  CHECK(warning[0].first == 40);
  CHECK(warning[0].last == 41);
  CHECK(warning[0].score == Approx(5.18));
  CHECK(warning[0].severity == AuditSeverity::warning);
  const auto severe = with_gap(12.0);
  REQUIRE(severe.size() == 1);
  CHECK(severe[0].severity == AuditSeverity::severe);
}

TEST_CASE("the self-similarity picture bins the route to at most matrix_cells a side", "[audit]") {
  // 100 distinct keyframes in cells of 4 (25 a side): only the diagonal cells score, at 1.
  RouteAudit::Config a;
  a.matrix_cells = 30;
  const RouteAudit audit = audit_route(distinct_route(100), Config{}, a);
  CHECK(audit.matrix.bin == 4);
  CHECK(audit.matrix.cells == 25);
  REQUIRE(audit.matrix.values.size() == 625);
  CHECK(audit.matrix.values[0] == Approx(1.0));
  CHECK(audit.matrix.values[7 * 25 + 7] == Approx(1.0));
  CHECK(audit.matrix.values[7 * 25 + 8] == Approx(0.0));
  const auto j = to_json(audit);
  CHECK(j["matrix"]["values"].size() == 625);
  CHECK(j["matrix"]["values"][0] == 255);
  CHECK(j["worst"].is_null());
}

TEST_CASE("the audit's configuration is read strictly from JSON", "[audit]") {
  const auto c = audit_config_from_json(nlohmann::json{{"few_objects", 2}, {"severe_ratio", 1.2}});
  CHECK(c.few_objects == 2);
  CHECK(c.severe_ratio == Approx(1.2));
  CHECK(c.min_separation_keyframes == 60);
  CHECK_THROWS_WITH(audit_config_from_json(nlohmann::json{{"few_object", 2}}),
                    Catch::Contains("few_object: unknown key"));
  CHECK_THROWS_WITH(audit_config_from_json(nlohmann::json{{"few_objects", 0}}), Catch::Contains("few_objects"));
  CHECK_THROWS_WITH(audit_config_from_json(nlohmann::json{{"info_ratio", 1.5}}), Catch::Contains("info_ratio"));
  CHECK(audit_config_from_json(to_json(RouteAudit::Config{})).info_ratio == Approx(0.75));
}

TEST_CASE("a long route is audited at every stride-th keyframe and still finds its look-alike", "[audit]") {
  // 3000 keyframes of one object each, class k % 80 at grid cell k / 80 (unlike each other);
  // 2000-2099 seen as 100-199. Past 750 keyframes every 4th is read: samples 500-524 against 25-49.
  Route r;
  r.camera = {856, 480};
  for (int k = 0; k < 3000; ++k) {
    const int c = k >= 2000 && k < 2100 ? k - 1900 : k;
    const int column = (c / 80) % 20, row = c / 1600;  // a cell per 80 keyframes
    const float x = 20.0f + 40.0f * static_cast<float>(column), y = 20.0f + 40.0f * static_cast<float>(row);
    Keyframe kf;
    kf.timestamp_s = 0.18 * k;
    kf.scene.objects.push_back({c % 80, "object", {x - 5, y - 5, x + 5, y + 5}, 0.9f});
    r.keyframes.push_back(std::move(kf));
  }
  RouteAudit::Config a;
  a.few_objects = 1;
  const RouteAudit audit = audit_route(r, Config{}, a);
  const auto found = look_alike_at(audit, 2050);
  REQUIRE(found);
  CHECK(found->first <= 2004);
  CHECK(found->last >= 2099);
  CHECK(found->like_first <= 104);
  CHECK(found->like_last >= 199);
  CHECK(found->severity == AuditSeverity::severe);
  CHECK(audit.matrix.bin == 15);
  CHECK(audit.findings.size() == 2);  // and 100-199 like 2000-2099
}
