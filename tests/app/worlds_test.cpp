// Generated worlds taught and repeated (experiment/worlds.hpp): no blind stretch, and the
// multi-world summary adds up.

#include <catch2/catch.hpp>

#include "experiment/experiment.hpp"
#include "experiment/worlds.hpp"
#include "semvtr/core/mission.hpp"

using namespace semvtr;

TEST_CASE("every kind of generated world is taught without a blind stretch", "[worlds]") {
  const Config config;
  for (const auto& k : world_kinds())
    for (std::uint64_t seed : {1u, 2u}) {
      INFO(k.name << " seed " << seed);
      const auto taught = experiment::teach(generate_world(k.kind, seed), config, seed);
      CHECK(blind_stretches(taught.route, config.mission).empty());
      CHECK(taught.route.size() >= 100);
    }
}

TEST_CASE("the multi-world summary's per-world counts add up to its totals", "[worlds]") {
  experiment::WorldsOptions o;
  o.kinds = {WorldKind::room};
  o.count = 2;
  o.trials = 2;
  o.seed = 5;
  const auto result = experiment::run_worlds(o);
  REQUIRE(result.worlds.size() == 2);
  CHECK(result.worlds[0].name == "room-5");
  CHECK(result.worlds[1].name == "room-6");
  const auto j = experiment::summary_json(result, o);
  int successes = 0, outcomes = 0;
  for (const auto& w : j["worlds"]) {
    CHECK(w["trials"] == 2);
    successes += w["successes"].get<int>();
    for (const auto& [name, n] : w["outcomes"].items()) outcomes += n.get<int>();
  }
  CHECK(outcomes == 4);
  CHECK(j["overall"]["trials"] == 4);
  CHECK(j["overall"]["successes"] == successes);
  CHECK(j["per_kind"]["room"]["successes"] == successes);
  CHECK(j["per_kind"]["room"]["worlds"] == 2);
  CHECK(j["first_seed"] == 5);
  CHECK(j["last_seed"] == 6);
}

TEST_CASE("a world's replay command regenerates it and repeats it with its own seed", "[worlds]") {
  experiment::WorldsOptions o;
  o.trials = 10;
  experiment::WorldRun w;
  w.kind = WorldKind::outdoor;
  w.seed = 17;
  w.name = "outdoor-17";
  CHECK(experiment::replay_command(w, o) ==
        "semvtr world generate --kind outdoor --seed 17 --out outdoor-17.json && semvtr experiment "
        "--teach outdoor-17.json --trials 10 --seed 17 --jobs 2 --out /tmp/outdoor-17");
}
