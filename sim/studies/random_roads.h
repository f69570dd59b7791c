// Random roads for the calibration suite: the promise "hit rate <= prescribed risk" must hold
// on roads nobody designed, not only on the hand-written files of assets/calibration/. A
// generator draws complete, self-contained scenario files (no `extends`) from a broad space
// of roads — AEB and ACC; uniform and Matérn friction with ℓ from 3 to 150 m; envelopes from
// ice to dry and random ones; sigmoid steps and patches; camera confidence; speeds and stop
// distances — each sweeping controller.risk over 1, 5, 10, 30 %. `fasp calibrate
// --random-roads K` writes them and runs them like any suite.
//
// The distributions are assumptions (the paper has none): they cover the suite's roads and
// beyond, and keep every road physically feasible (the ego can reach the planned speed
// before the stop begins at the lower friction bound, see RandomRoadToml).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fasp::sim {

struct RandomRoadTransition {
  double at_m = 0.0, width_m = 0.0, lower = 0.0, upper = 0.0;
};

struct RandomRoad {
  std::string stem;         // file stem, e.g. "road_007_aeb_matern"
  std::string description;  // one line: what the road is
  bool acc = false;
  double lower = 0.0, upper = 0.0;
  bool spatially_uniform = false;
  double length_scale_m = 15.0;
  std::vector<RandomRoadTransition> transitions;
  bool camera = false;
  double camera_view_m = 100.0, camera_confidence = 1.0;
  double initial_speed_kph = 0.0, ref_speed_kph = 0.0;
  // AEB
  double braking_start_m = 0.0, stop_at_m = 0.0;
  // ACC
  double gap_m = 0.0, lead_speed_kph = 0.0, lead_brake_at_m = 0.0;
  double road_length_m = 0.0, max_time_s = 0.0;
  /// `scenario.vehicle` ("": the built-in vehicle). The generator leaves it empty.
  std::string vehicle;
  /// > 0: the road's one controller.risk, written in [controller] instead of the risk sweep
  /// (fasp falsify's candidates). The generator leaves it 0 (the sweep).
  double risk = 0.0;
};

/// `count` roads drawn deterministically from `seed` (road i depends only on seed and i).
std::vector<RandomRoad> GenerateRandomRoads(int count, std::uint64_t seed);

/// The road as a self-contained scenario file (TOML), with the risk sweep of the suite.
std::string RandomRoadToml(const RandomRoad& road, std::uint64_t seed);

/// The road's scenario file after `header` (comment lines, each starting with "#", ending in
/// a newline): [scenario] to [sim], then the risk sweep, or nothing when road.risk > 0 (the
/// risk is then in [controller]). RandomRoadToml is this with its own header.
std::string RoadScenarioToml(const RandomRoad& road, const std::string& header);

}  // namespace fasp::sim
