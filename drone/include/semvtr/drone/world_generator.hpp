#pragma once
// Worlds drawn at random within the ranges real places have (issue 16): a room, a hall, a
// corridor, a warehouse, an outdoor park, a loop. The same (kind, seed) gives the same world on
// any platform (the draws of detail/random.hpp from one std::mt19937_64).
//
// By construction every generated world
// - keeps its rounded teach path clear of walls, objects and the arena's edge by the vehicle's
//   radius plus clearance_margin_m;
// - shows the detector enough objects all along the route: at every density_spacing_m of the
//   path, facing along it at the teach altitude, the objects in view (the simulator's noise-free
//   view: visible fraction and box size as the detector requires) sum to at least
//   min_expected_objects detections (recall x detectability x class recall), but for runs no
//   longer than max_thin_m (a corner close to a wall); where they do not, an object is added
//   beside the path ahead, and a world that cannot be mended is drawn again;
// - has its repeat start disc inside the arena (shrunk by the vehicle radius) and clear of
//   obstacles over at least min_start_clear_fraction of its area.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "semvtr/drone/world.hpp"

namespace semvtr {

enum class WorldKind { room, hall, corridor, warehouse, outdoor, loop };

// What a kind is, for `semvtr world kinds` and the tests: its name, one line, and the ranges its
// arena's long and short sides are drawn in (metres).
struct WorldKindInfo {
  WorldKind kind;
  std::string_view name;
  std::string_view summary;
  double min_length_m, max_length_m;  // the arena's longer side
  double min_width_m, max_width_m;    // its shorter side
  bool outdoor;                       // success radius up to 1 m, higher altitude
};

const std::vector<WorldKindInfo>& world_kinds();
const WorldKindInfo& world_kind_info(WorldKind kind);
// nullopt for a name that is not a kind.
std::optional<WorldKind> world_kind_named(std::string_view name);

struct GeneratorConfig {
  double clearance_margin_m = 0.3;         // path to obstacles, beyond the vehicle radius
  double density_spacing_m = 0.25;         // the path is checked this often (arc length)
  double min_expected_objects = 2.0;       // expected detections in view at every check ...
  double max_thin_m = 0.5;                 // ... but for runs of checks this long (teach: 2.3 s)
  double min_start_clear_fraction = 0.75;  // of the start disc's area clear of obstacles
  int max_added_objects = 120;             // objects added to mend thin stretches, per attempt
  int max_attempts = 100;                  // draws of a world before giving up (std::runtime_error)
};

// A world of `kind` drawn from `seed`; named "<kind>-<seed>", its description says how to
// regenerate it.
World generate_world(WorldKind kind, std::uint64_t seed, const GeneratorConfig& config = {});

// The checks the generator applies, for tests and reports.
// Smallest distance from the rounded teach path (sampled every 0.05 m) to a wall, an object's
// footprint or the arena's edge, metres.
double path_clearance_m(const World& world);
// Expected detections in view at every `spacing_m` of the path (see above), in path order.
std::vector<double> expected_objects_along_path(const World& world, double spacing_m);
// Share of the repeat start disc's area (sampled on a grid) where a start is clear of obstacles.
double start_disc_clear_fraction(const World& world);
// Whether the start disc, grown by the vehicle radius, lies inside the arena.
bool start_disc_inside_arena(const World& world);

}  // namespace semvtr
