// The heading-aided lateral offset on the simulator's own detections: stand beside taught poses
// and compare the estimate with the displacement.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "experiment/experiment.hpp"
#include "semvtr/core/funnel_controller.hpp"
#include "semvtr/core/similarity.hpp"
#include "semvtr/drone/simulator.hpp"

using namespace semvtr;

TEST_CASE("beside taught poses the lateral estimate finds the displacement", "[experiment][lateral]") {
  const World world = default_world();
  const Config config;
  const auto taught = experiment::teach(world, config, 1);
  const auto route = std::make_shared<const Route>(taught.route);
  const FunnelController fc(route, config.controller, config.similarity, config.lens);
  Simulator sim(world, 7);  // another flight: its own heading bias, its own detector noise
  for (double d : {-0.4, 0.4}) {
    std::vector<double> estimates;
    int poses = 0;
    for (std::size_t k = 0; k < route->size(); k += 5, ++poses) {
      Pose p = *route->keyframes[k].T_world_body;
      p.x += d * std::sin(p.yaw), p.y -= d * std::cos(p.yaw);  // d metres to the right
      sim.set_pose(p);
      const Scene now = filter_detections(sim.detect(), config.filter);
      const auto out = fc.control(now, KeyframeIndex{static_cast<int>(k)},
                                  {std::nullopt, route->keyframes[k].heading_rad, std::nullopt, std::nullopt});
      if (out.lateral.valid) estimates.push_back(out.lateral.right_m);
    }
    INFO("displacement " << d << " m, " << estimates.size() << " estimates at " << poses << " poses");
    // Two objects must agree, so views of one object (or none) give no estimate: a third of them.
    CHECK(estimates.size() >= 0.5 * poses);
    std::nth_element(estimates.begin(), estimates.begin() + estimates.size() / 2, estimates.end());
    CHECK(estimates[estimates.size() / 2] == Approx(d).margin(0.12));
  }
}
