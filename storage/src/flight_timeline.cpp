#include "semvtr/storage/flight_timeline.hpp"

#include <algorithm>
#include <cmath>

#include "detail/flight_records.hpp"
#include "semvtr/storage/flight_store.hpp"

namespace semvtr {
namespace {

std::string band_state(const FlightTick& t) {
  if (t.step.state == MissionState::repeating && t.step.repeat && !t.step.repeat->localized) return "lost";
  return std::string(to_string(t.step.state));
}

FlightSample sample_of(const FlightTick& t) {
  FlightSample s;
  s.tick = t.index;
  s.t_s = t.t_s;
  s.pose = t.vehicle.T_world_body;
  if (const auto& r = t.step.repeat) {
    if (r->keyframe) s.keyframe = r->keyframe->value;
    if (r->match) s.score = r->match->score;
    s.localized = r->localized;
  }
  return s;
}

// Every step-th of `all`, and the last one: at most `max` (>= 2).
std::vector<FlightSample> spread(std::vector<FlightSample> all, std::size_t max) {
  max = std::max<std::size_t>(max, 2);
  if (all.size() <= max) return all;
  std::vector<FlightSample> out;
  const double step = double(all.size() - 1) / double(max - 1);
  for (std::size_t i = 0; i < max; ++i) out.push_back(all[std::size_t(std::lround(double(i) * step))]);
  return out;
}

}  // namespace

FlightTimeline read_flight_timeline(const std::filesystem::path& file, std::size_t max_samples) {
  FlightReader reader(file);
  FlightTimeline tl;
  std::vector<FlightSample> all;
  while (const std::optional<FlightTick> t = reader.next_tick()) {
    if (tl.ticks++ == 0) tl.first_s = t->t_s;
    tl.last_s = t->t_s;
    const std::string state = band_state(*t);
    if (tl.bands.empty() || tl.bands.back().state != state)
      tl.bands.push_back({state, t->index, t->index, t->t_s, t->t_s});
    tl.bands.back().to_tick = t->index;
    tl.bands.back().to_s = t->t_s;
    all.push_back(sample_of(*t));
  }
  tl.samples = spread(std::move(all), max_samples);
  tl.images = reader.image_refs();
  std::stable_sort(tl.images.begin(), tl.images.end(), [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
  tl.heatmaps = reader.heatmap_refs();
  std::stable_sort(tl.heatmaps.begin(), tl.heatmaps.end(), [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
  for (const Keyframe& k : reader.route().keyframes) tl.route_path.push_back(k.T_world_body);
  tl.problems = reader.problems();
  return tl;
}

const FlightImageRef* nearest_image(const FlightTimeline& timeline, double t_s) {
  const auto& images = timeline.images;
  if (images.empty()) return nullptr;
  const auto after =
      std::lower_bound(images.begin(), images.end(), t_s, [](const auto& i, double t) { return i.t_s < t; });
  if (after == images.begin()) return &*after;
  if (after == images.end()) return &images.back();
  const auto before = after - 1;
  return t_s - before->t_s <= after->t_s - t_s ? &*before : &*after;
}

const FlightHeatmapRef* heatmap_at(const FlightTimeline& timeline, double t_s) {
  const auto& heatmaps = timeline.heatmaps;
  const auto after =
      std::upper_bound(heatmaps.begin(), heatmaps.end(), t_s, [](double t, const auto& h) { return t < h.t_s; });
  return after == heatmaps.begin() ? nullptr : &*(after - 1);
}

namespace {

// The record of `type` at `offset` in `file`, whole and verified.
detail::FlightRecord record_at(const std::filesystem::path& file, std::uint64_t offset, detail::FlightRecordType type,
                               const char* what) {
  detail::FlightRecords records(file);
  records.seek(offset);
  std::optional<detail::FlightRecord> r = records.next();
  if (!r || r->offset != offset || r->type != type)
    throw StoreError(StoreError::Kind::corrupt,
                     file.string() + ": no whole " + what + " record at byte " + std::to_string(offset));
  return std::move(*r);
}

}  // namespace

FlightHeatmap read_flight_heatmap(const std::filesystem::path& file, const FlightHeatmapRef& ref) {
  const detail::FlightRecord r = record_at(file, ref.offset, detail::FlightRecordType::heatmap, "heatmap");
  try {
    return detail::decode_heatmap(r.payload);
  } catch (const StoreError& e) {
    throw StoreError(StoreError::Kind::corrupt,
                     file.string() + ": byte " + std::to_string(ref.offset) + ": " + e.what());
  }
}

FlightImage read_flight_image(const std::filesystem::path& file, const FlightImageRef& ref) {
  const detail::FlightRecord r = record_at(file, ref.offset, detail::FlightRecordType::image, "image");
  return {detail::decode_image_time(r.payload), detail::decode_image_jpeg(r.payload)};
}

}  // namespace semvtr
