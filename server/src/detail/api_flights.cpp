// The recorded flights (issue 18): list, summary, a page of ticks, the timeline and camera images
// for the console's scrubber, delete. Reading streams the
// flight's file: a page never holds the whole flight.

#include <charconv>
#include <cmath>
#include <cstdio>

#include "detail/api.hpp"
#include "detail/api_errors.hpp"
#include "semvtr/storage/flight_changes.hpp"

namespace semvtr::server::detail {

using nlohmann::json;
using R = const HttpRequest&;
using P = const std::vector<std::string>&;

namespace {

constexpr std::int64_t kMaxTicksPage = 500;  // ticks in one answer of GET /api/flights/{id}/ticks

json events_json(const std::vector<FlightEvent>& events) {
  json out = json::array();
  for (const FlightEvent& e : events)
    out.push_back({{"tick", e.tick}, {"t_s", e.t_s}, {"keyframe", e.keyframe ? json(*e.keyframe) : json()}});
  return out;
}

// The list's row: what it is, when, how long, how it ended, its size.
json flight_row_json(const FlightSummary& s) {
  return {{"id", s.id},
          {"kind", to_string(s.header.kind)},
          {"route_id", s.header.route_id},
          {"route_name", s.header.route_name},
          {"started_utc", s.header.started_utc},
          {"duration_s", s.duration_s},
          {"ticks", s.ticks},
          {"outcome", s.outcome},
          {"recording", s.recording},
          {"bytes", s.bytes}};
}

json flight_summary_json(const FlightSummary& s) {
  json j = flight_row_json(s);
  j["reason"] = s.reason;
  j["images"] = s.images;
  j["relocalized"] = events_json(s.relocalized);
  j["lost"] = events_json(s.lost);
  j["camera"] = {{"width_px", s.header.camera.width_px}, {"height_px", s.header.camera.height_px}};
  j["software_version"] = s.header.software_version;
  j["metadata"] = s.header.metadata;
  j["config"] = s.header.config;
  j["problems"] = s.problems;
  return j;
}

// ?name as a tick index (0 ..), or `fallback` without it.
std::int64_t tick_param(const HttpRequest& r, const char* name, std::int64_t fallback) {
  const auto text = query_value(r.query(), name);
  if (!text) return fallback;
  std::int64_t value = -1;
  const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), value);
  if (ec != std::errc() || end != text->data() + text->size() || value < 0)
    fail(400, "bad_request", std::string(name) + ": expected a tick index (0, 1, ...), got '" + *text + "'");
  return value;
}

double cm(double v) { return std::round(v * 100) / 100; }
double ms(double v) { return std::round(v * 1000) / 1000; }

// [x, y] in metres, null when unknown, for the map.
json path_json(const std::vector<std::optional<Pose>>& poses) {
  json path = json::array();
  for (const auto& p : poses) path.push_back(p ? json::array({cm(p->x), cm(p->y)}) : json());
  return path;
}

// Where the route's keyframes were taught.
json route_path_json(const Route& route) {
  std::vector<std::optional<Pose>> poses;
  for (const Keyframe& k : route.keyframes) poses.push_back(k.T_world_body);
  return path_json(poses);
}

// What `read` reads, a damaged flight being the operator's to delete (422), not a server fault.
template <class Read> auto readable(Read read) -> decltype(read()) {
  try {
    return read();
  } catch (const StoreError& e) {
    if (e.kind != StoreError::Kind::corrupt) throw;
    fail(422, "unreadable", e.what());
  }
}

FlightTimeline timeline_of(const FlightStore& flights, const std::string& id) {
  return readable([&] { return flights.timeline(id); });
}

// The samples as columns (compact): tick, t_s, keyframe, score, localized, x, y.
json samples_json(const std::vector<FlightSample>& samples) {
  json tick = json::array(), t = json::array(), keyframe = json::array(), score = json::array(),
       localized = json::array(), x = json::array(), y = json::array();
  for (const FlightSample& s : samples) {
    tick.push_back(s.tick);
    t.push_back(ms(s.t_s));
    keyframe.push_back(s.keyframe ? json(*s.keyframe) : json());
    score.push_back(s.score ? json(ms(*s.score)) : json());
    localized.push_back(s.localized);
    x.push_back(s.pose ? json(cm(s.pose->x)) : json());
    y.push_back(s.pose ? json(cm(s.pose->y)) : json());
  }
  return {{"tick", tick}, {"t_s", t}, {"keyframe", keyframe}, {"score", score}, {"localized", localized},
          {"x", x},       {"y", y}};
}

json timeline_json(const FlightSummary& summary, const FlightTimeline& tl) {
  json bands = json::array(), images = json::array();
  for (const FlightBand& b : tl.bands)
    bands.push_back({{"state", b.state},
                     {"from_tick", b.from_tick},
                     {"to_tick", b.to_tick},
                     {"from_s", b.from_s},
                     {"to_s", b.to_s}});
  for (const FlightImageRef& i : tl.images) images.push_back(i.t_s);
  json heatmaps = json::array();
  for (const FlightHeatmapRef& h : tl.heatmaps) heatmaps.push_back(h.t_s);
  return {{"id", summary.id},
          {"kind", to_string(summary.header.kind)},
          {"route_id", summary.header.route_id},
          {"recording", summary.recording},
          {"camera", {{"width_px", summary.header.camera.width_px}, {"height_px", summary.header.camera.height_px}}},
          {"ticks", tl.ticks},
          {"from_s", tl.first_s},
          {"to_s", tl.last_s},
          {"bands", bands},
          {"samples", samples_json(tl.samples)},
          {"images", images},
          {"heatmaps", heatmaps},
          {"path", path_json(tl.route_path)},
          {"problems", tl.problems}};
}

// ?t as seconds on the ticks' clock, inside [from_s, to_s] (a hundredth of a second either way).
double time_param(const HttpRequest& r, const FlightTimeline& tl) {
  const auto text = query_value(r.query(), "t");
  if (!text) fail(400, "bad_request", "t: missing; expected seconds on the flight's clock (ticks' t_s)");
  double value = 0;
  const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), value);
  if (ec != std::errc() || end != text->data() + text->size() || !std::isfinite(value))
    fail(400, "bad_request", "t: expected seconds (a number), got '" + *text + "'");
  constexpr double kSlack = 0.01;
  if (tl.ticks == 0 || value < tl.first_s - kSlack || value > tl.last_s + kSlack) {
    char range[96];
    std::snprintf(range, sizeof range, "%.3f .. %.3f s", tl.first_s, tl.last_s);
    fail(400, "bad_request",
         "t: " + *text + " s is outside the flight (" + (tl.ticks ? std::string(range) : "it has no ticks") + ")");
  }
  return value;
}

// A flight's summary and timeline, and the request's ?t on its clock: what the scrubber's
// image and heatmap read.
struct FlightAt {
  FlightSummary summary;
  FlightTimeline timeline;
  double t_s = 0;
};
FlightAt flight_at(const FlightStore& flights, const std::string& id, const HttpRequest& r) {
  FlightSummary summary = flights.summary(id);  // bad_id, not_found
  FlightTimeline tl = timeline_of(flights, id);
  const double t = time_param(r, tl);
  return {std::move(summary), std::move(tl), t};
}

// The document of a route that reads a flight at ?t (flight_at): a bad t is a 400, an unknown
// flight or nothing recorded a 404, a damaged record a 422.
RouteDoc read_at_time(std::string summary) {
  RouteDoc doc(std::move(summary));
  doc.query_param("t", {{"type", "number"}}).error(400).error(404).error(422);
  return doc;
}

json flight_changes_json(const std::string& id, const FlightSummary& summary, const FlightChanges& changes) {
  json j = to_json(changes.report);
  j["id"] = id;
  j["route_id"] = summary.header.route_id;
  j["route_name"] = changes.route.name;
  j["outcome"] = summary.outcome;
  j["path"] = route_path_json(changes.route);
  j["problems"] = changes.problems;
  return j;
}

constexpr int kMaxHistoryRepeats = 50;  // repeats GET /api/routes/{id}/changes reads at most

// ?last as a count of repeats, 1..kMaxHistoryRepeats.
int last_param(const HttpRequest& r) {
  const auto text = query_value(r.query(), "last");
  if (!text) return 20;
  int value = 0;
  const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), value);
  if (ec != std::errc() || end != text->data() + text->size() || value < 1 || value > kMaxHistoryRepeats)
    fail(400, "bad_request",
         "last: expected a count of repeats 1.." + std::to_string(kMaxHistoryRepeats) + ", got '" + *text + "'");
  return value;
}

}  // namespace

void Api::add_flight_routes() {
  add("GET", "/api/flights/{id}/changes", Role::observer,
      RouteDoc("A repeat's change report: the route's taught objects seen as taught, displaced, missing, and new "
               "objects, per stretch")
          .error(404)
          .error(422),
      [this](R, P p, Role) {
        const FlightStore& flights = pipeline_.flights();
        const FlightSummary summary = flights.summary(p[0]);  // bad_id, not_found
        // A teach, or a flight damaged beyond reading: the operator's to know, no server fault.
        const FlightChanges changes = readable([&] { return flight_changes(flights.path(p[0])); });
        return json_response(200, flight_changes_json(p[0], summary, changes));
      });
  add("GET", "/api/routes/{id}/changes", Role::observer,
      RouteDoc("Over the route's recorded repeats (the last `last`, default 20): the objects missing again and "
               "again, and the stretches that rely on them")
          .query_param("last", {{"type", "integer"}, {"minimum", 1}, {"maximum", kMaxHistoryRepeats}})
          .error(404),
      [this](R r, P p, Role) {
        const std::string& route_id = p[0];
        const int last = last_param(r);
        const FlightStore& flights = pipeline_.flights();
        std::vector<std::string> ids;
        for (const FlightSummary& s : flights.list())
          if (s.header.kind == FlightKind::repeat && s.header.route_id == route_id && !s.recording) ids.push_back(s.id);
        if (ids.empty() && !store_.exists(route_id))
          fail(404, "not_found", "no route " + route_id + " and no repeat of it");
        if (int(ids.size()) > last) ids.erase(ids.begin(), ids.end() - last);
        std::vector<std::filesystem::path> files;
        for (const std::string& id : ids) files.push_back(flights.path(id));
        const FlightsHistory h = flights_history(files);
        json repeats = json::array(), skipped = json::array();
        for (std::size_t i = 0; i < h.flights.size(); ++i)
          repeats.push_back({{"id", h.files[i].stem().string()},
                             {"ticks", h.flights[i].report.ticks},
                             {"counts", to_json(h.flights[i].report)["counts"]},
                             {"problems", h.flights[i].problems}});
        for (const auto& s : h.skipped) skipped.push_back({{"id", s.file.stem().string()}, {"reason", s.reason}});
        json out = to_json(h.history);
        out["route_id"] = route_id;
        out["repeats_read"] = repeats;
        out["skipped"] = skipped;
        out["path"] = h.flights.empty() ? json::array() : route_path_json(h.flights.front().route);
        return json_response(200, out);
      });
  add("GET", "/api/flights", Role::observer, RouteDoc("Every recorded teach and repeat, oldest first"),
      [this](R, P, Role) {
        json flights = json::array();
        for (const FlightSummary& s : pipeline_.flights().list()) flights.push_back(flight_row_json(s));
        return json_response(200, {{"flights", flights}});
      });
  add("GET", "/api/flights/{id}", Role::observer,
      RouteDoc("A flight's summary: outcome, duration, where it relocalized and where it lost itself").error(404),
      [this](R, P p, Role) { return json_response(200, flight_summary_json(pipeline_.flights().summary(p[0]))); });
  add("GET", "/api/flights/{id}/ticks", Role::observer,
      RouteDoc("A page of a flight's ticks [from, to): inputs and decisions, at most 500")
          .query_param("from", {{"type", "integer"}, {"minimum", 0}})
          .query_param("to", {{"type", "integer"}, {"minimum", 0}})
          .error(404)
          .error(422),
      [this](R r, P p, Role) {
        const std::int64_t from = tick_param(r, "from", 0);
        const std::int64_t to = tick_param(r, "to", from + kMaxTicksPage);
        if (to < from) fail(400, "bad_request", "to: must not be before from (" + std::to_string(from) + ")");
        const std::int64_t end = std::min(to, from + kMaxTicksPage);
        json ticks = json::array();
        for (const FlightTick& t : readable([&] { return pipeline_.flights().ticks(p[0], from, end, kMaxTicksPage); }))
          ticks.push_back(to_json(t));
        const bool more = end < to && std::int64_t(ticks.size()) == end - from;
        return json_response(
            200, {{"id", p[0]}, {"from", from}, {"to", end}, {"ticks", ticks}, {"next", more ? json(end) : json()}});
      });
  add("GET", "/api/flights/{id}/timeline", Role::observer,
      RouteDoc("A flight at a glance: its state bands, a trace of at most 2000 samples (keyframe, score, "
               "trail), the times of its camera images and a repeat's route path")
          .error(404)
          .error(422),
      [this](R, P p, Role) {
        const FlightSummary summary = pipeline_.flights().summary(p[0]);  // bad_id, not_found
        return json_response(200, timeline_json(summary, timeline_of(pipeline_.flights(), p[0])));
      });
  add("GET", "/api/flights/{id}/image", Role::observer,
      read_at_time(
          "The flight's camera JPEG recorded nearest ?t (seconds on the ticks' clock); its own time in X-Image-Time")
          .answers(200, "JPEG, 320 px wide", "image/jpeg"),
      [this](R r, P p, Role) {
        const FlightStore& flights = pipeline_.flights();
        const auto [summary, tl, t] = flight_at(flights, p[0], r);
        const FlightImageRef* ref = nearest_image(tl, t);
        if (!ref) fail(404, "not_found", "flight " + p[0] + " recorded no camera image");
        const FlightImage image = readable([&] { return read_flight_image(flights.path(p[0]), *ref); });
        HttpResponse out;
        out.content_type = "image/jpeg";
        out.body.assign(image.jpeg.begin(), image.jpeg.end());
        char at[32];
        std::snprintf(at, sizeof at, "%.17g", image.t_s);
        out.headers.emplace_back("X-Image-Time", at);
        if (!summary.recording) out.headers.emplace_back("Cache-Control", "max-age=3600");
        return out;
      });
  add("GET", "/api/flights/{id}/heatmap", Role::observer,
      read_at_time("A repeat's heatmap as the console showed it at ?t (seconds on the ticks' clock): the last one "
                   "recorded at or before t, with its tick"),
      [this](R r, P p, Role) {
        const FlightStore& flights = pipeline_.flights();
        const auto [summary, tl, t] = flight_at(flights, p[0], r);
        if (tl.heatmaps.empty())
          fail(404, "not_found",
               "flight " + p[0] + " recorded no heatmap (a teach, or recorded before heatmaps were or without them)");
        const FlightHeatmapRef* ref = heatmap_at(tl, t);
        if (!ref) {
          char first[32];
          std::snprintf(first, sizeof first, "%.3f", tl.heatmaps.front().t_s);
          fail(404, "not_found",
               "flight " + p[0] + " has no heatmap yet at t " + query_value(r.query(), "t").value() +
                   " s: its first is at " + first + " s");
        }
        const FlightHeatmap h = readable([&] { return read_flight_heatmap(flights.path(p[0]), *ref); });
        json out = heatmap_json(h.window, std::size_t(std::max(0, h.route_size)), json());
        out["id"] = p[0];
        out["tick"] = h.tick;
        out["t_s"] = h.t_s;
        HttpResponse answer = json_response(200, out);
        if (!summary.recording) answer.headers.emplace_back("Cache-Control", "max-age=3600");
        return answer;
      });
  add("DELETE", "/api/flights/{id}", Role::operator_,
      RouteDoc("Delete a flight (409 while it is recorded)").error(404).error(409), [this](R, P p, Role) {
        pipeline_.flights().remove(p[0]);
        return json_response(200, {{"deleted", p[0]}});
      });
}

}  // namespace semvtr::server::detail
