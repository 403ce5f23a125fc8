#include <exception>

#include "detail/flight_records.hpp"
#include "semvtr/storage/flight_store.hpp"

namespace semvtr {

using detail::FlightRecord;
using detail::FlightRecordType;

FlightReader::FlightReader(const std::filesystem::path& file)
    : records_(std::make_unique<detail::FlightRecords>(file)) {
  const std::optional<FlightRecord> first = records_->next();
  if (!first || first->type != FlightRecordType::header)
    throw StoreError(StoreError::Kind::corrupt, file.string() + ": the flight has no whole header record" +
                                                    (problems().empty() ? "" : " (" + problems().front() + ")"));
  try {
    header_ = detail::decode_header(first->payload);
  } catch (const StoreError& e) {
    throw StoreError(StoreError::Kind::corrupt, file.string() + ": " + e.what());
  }
  route_.name = header_.route_name;
  route_.camera = header_.camera;
  first_tick_ = next_tick();  // reads the route's keyframes on the way
}

FlightReader::~FlightReader() = default;
FlightReader::FlightReader(FlightReader&&) noexcept = default;
FlightReader& FlightReader::operator=(FlightReader&&) noexcept = default;

const std::vector<std::string>& FlightReader::problems() const { return records_->problems(); }

std::optional<FlightTick> FlightReader::next_tick() {
  if (first_tick_) return std::exchange(first_tick_, std::nullopt);
  while (std::optional<FlightRecord> r = records_->next()) {
    try {
      switch (r->type) {
        case FlightRecordType::tick:
          return detail::decode_tick(r->payload);
        case FlightRecordType::image:
          image_refs_.push_back({detail::decode_image_time(r->payload), r->offset});
          ++images_;
          break;
        case FlightRecordType::heatmap: {
          const auto [tick, t_s] = detail::decode_heatmap_time(r->payload);
          heatmap_refs_.push_back({tick, t_s, r->offset});
          break;
        }
        case FlightRecordType::end:
          end_ = detail::decode_end(r->payload);
          break;
        case FlightRecordType::keyframe:
          route_.keyframes.push_back(detail::decode_route_keyframe(r->payload));
          break;
        case FlightRecordType::header:
          records_->undecodable(*r, "a second header");
          break;
      }
    } catch (const StoreError& e) {
      records_->undecodable(*r, e.what());
    }
  }
  return std::nullopt;
}

}  // namespace semvtr
