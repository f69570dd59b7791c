// Random roads (fasp calibrate --random-roads): every generated file is a valid scenario that
// says what it is, the draw is deterministic and road i does not depend on how many roads are
// drawn, and the space is covered (AEB and ACC, uniform and Matérn, steps, patches, camera).
#include "sim/studies/random_roads.h"

#include <cmath>
#include <set>
#include <string>

#include <catch2/catch.hpp>

#include "sim/scenario/scenario.h"

namespace {

using fasp::sim::GenerateRandomRoads;
using fasp::sim::RandomRoad;
using fasp::sim::RandomRoadToml;

TEST_CASE("random roads are valid scenario files sweeping the suite's risks", "[sim][random_roads]") {
  const auto roads = GenerateRandomRoads(200, 7);
  REQUIRE(roads.size() == 200);
  int acc = 0, uniform = 0, steps = 0, patches = 0, camera = 0;
  std::set<std::string> stems;
  for (const RandomRoad& r : roads) {
    INFO(r.stem << ": " << r.description);
    const std::string text = RandomRoadToml(r, 7);
    fasp::sim::ScenarioSet set;
    REQUIRE_NOTHROW(set = fasp::sim::ParseScenario(text, "/nonexistent/" + r.stem + ".toml"));
    REQUIRE(set.combinations.size() == 4);
    CHECK(set.combinations[0].controller.risk == Approx(0.01));
    CHECK(set.combinations[3].controller.risk == Approx(0.30));
    stems.insert(r.stem);
    CHECK(r.lower > 0.0);
    CHECK(r.lower <= r.upper);
    CHECK(r.initial_speed_kph <= r.ref_speed_kph);
    if (r.acc) {
      ++acc;
      CHECK(r.lead_speed_kph < r.initial_speed_kph + 1e-9);
      CHECK(r.road_length_m > r.lead_brake_at_m + r.gap_m);
    } else {
      CHECK(r.braking_start_m < r.stop_at_m);
      CHECK(r.stop_at_m + 50.0 < r.road_length_m);
      // Room before the stop: the reference speed can be shed at half the lowest lower bound.
      double mu_min = r.lower;
      for (const auto& t : r.transitions) mu_min = std::min(mu_min, t.lower);
      const double v_ref = r.ref_speed_kph / 3.6;
      CHECK(r.braking_start_m >= v_ref * v_ref / (9.81 * mu_min) - 1.0);
    }
    uniform += r.spatially_uniform ? 1 : 0;
    CHECK((!r.spatially_uniform || r.transitions.empty()));
    steps += r.transitions.size() == 1 ? 1 : 0;
    patches += r.transitions.size() == 2 ? 1 : 0;
    camera += r.camera ? 1 : 0;
    CHECK(text.find(r.description) != std::string::npos);
  }
  CHECK(stems.size() == roads.size());
  // Each kind is drawn with probability 0.15–0.3: all appear among 200 roads.
  CHECK(acc >= 20);
  CHECK(uniform >= 20);
  CHECK(steps >= 10);
  CHECK(patches >= 10);
  CHECK(camera >= 20);
}

TEST_CASE("random roads are deterministic and road i depends only on the seed and i", "[sim][random_roads]") {
  const auto a = GenerateRandomRoads(30, 3);
  const auto b = GenerateRandomRoads(10, 3);
  const auto c = GenerateRandomRoads(10, 4);
  int differ = 0;
  for (int i = 0; i < 10; ++i) {
    CHECK(RandomRoadToml(a[i], 3) == RandomRoadToml(b[i], 3));
    differ += a[i].description != c[i].description ? 1 : 0;
  }
  CHECK(differ >= 8);
}

}  // namespace
