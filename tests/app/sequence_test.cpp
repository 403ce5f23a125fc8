// The sequence experiment (experiment/sequence.hpp): one experience kept per day, loaded the
// next day, and day 0 with no experience repeats exactly as the single teach.

#include <catch2/catch.hpp>

#include <filesystem>

#include "experiment/sequence.hpp"
#include "semvtr/storage/route_store.hpp"

using namespace semvtr;

TEST_CASE("a two-day sequence keeps an experience a day and loads it the next", "[sequence]") {
  const auto dir = std::filesystem::temp_directory_path() / "semvtr-sequence-test";
  std::filesystem::remove_all(dir);
  experiment::SequenceOptions o;
  o.world = default_world();
  o.drift.days = 2;
  o.trials = 2;
  o.seed = 1;
  o.out_dir = dir.string();
  const auto result = experiment::run_sequence(o);
  REQUIRE(result.days.size() == 3);
  CHECK(result.days[0].experiences == 0);
  // Without experiences, both conditions are the same trials.
  for (std::size_t k = 0; k < 2; ++k) {
    CHECK(result.days[0].with[k].outcome == result.days[0].single[k].outcome);
    CHECK(result.days[0].with[k].completion_time_s == result.days[0].single[k].completion_time_s);
  }
  int kept = 0;
  for (const auto& d : result.days) {
    CHECK(d.experiences == kept);
    kept += d.kept.empty() ? 0 : 1;
  }
  CHECK(RouteStore(dir / "store").experiences("route").size() == static_cast<std::size_t>(kept));
  const auto j = experiment::sequence_json(result, o);
  CHECK(j["per_day"].size() == 3);
  std::filesystem::remove_all(dir);
}
