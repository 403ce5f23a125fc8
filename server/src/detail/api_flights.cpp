// The recorded flights (issue 18): list, summary, a page of ticks, delete. Reading streams the
// flight's file: a page never holds the whole flight.

#include <charconv>

#include "detail/api.hpp"
#include "detail/api_errors.hpp"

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
  return {{"id", s.id}, {"kind", to_string(s.header.kind)}, {"route_id", s.header.route_id},
          {"route_name", s.header.route_name}, {"started_utc", s.header.started_utc}, {"duration_s", s.duration_s},
          {"ticks", s.ticks}, {"outcome", s.outcome}, {"recording", s.recording}, {"bytes", s.bytes}};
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

// A damaged flight is the operator's to delete, not a server fault.
std::vector<FlightTick> page_of_ticks(const FlightStore& flights, const std::string& id, std::int64_t from,
                                      std::int64_t to) {
  try {
    return flights.ticks(id, from, to, kMaxTicksPage);
  } catch (const StoreError& e) {
    if (e.kind != StoreError::Kind::corrupt) throw;
    fail(422, "unreadable", e.what());
  }
}

}  // namespace

void Api::add_flight_routes() {
  add("GET", "/api/flights", Role::observer, RouteDoc("Every recorded teach and repeat, oldest first"), [this](R, P, Role) {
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
    for (const FlightTick& t : page_of_ticks(pipeline_.flights(), p[0], from, end)) ticks.push_back(to_json(t));
    const bool more = end < to && std::int64_t(ticks.size()) == end - from;
    return json_response(200, {{"id", p[0]}, {"from", from}, {"to", end}, {"ticks", ticks},
                               {"next", more ? json(end) : json()}});
  });
  add("DELETE", "/api/flights/{id}", Role::operator_, RouteDoc("Delete a flight (409 while it is recorded)").error(404).error(409),
      [this](R, P p, Role) {
    pipeline_.flights().remove(p[0]);
    return json_response(200, {{"deleted", p[0]}});
  });
}

}  // namespace semvtr::server::detail
