// The space of roads `fasp falsify` searches: a box of named parameters (envelopes, length
// scale, transitions and patches, camera, speeds, stop distances, vehicle, risk), read from a
// space file (TOML, docs/falsify.md), and the map from a point of the box to a complete,
// physically feasible road (a RandomRoad with one controller.risk, written by
// RoadScenarioToml). Every parameter of the mode has a default, so a space file names only
// what it varies or fixes differently.
//
// A number parameter is searched over [lo, hi] on a linear or a log scale, through its
// normalised coordinate u in [0, 1] (x = lo + u (hi − lo), or lo (hi/lo)^u); a choice
// parameter over a list of values (its coordinate is the index). A fixed parameter has
// lo == hi, or one choice. The searches (sim/studies/falsify.h) only see the coordinates.
//
// Feasibility is the random roads' (sim/studies/random_roads.cpp): the AEB braking point leaves room
// to shed the reference speed at half the lowest lower bound before the stop begins, and the
// ACC ego speed is capped so that the gap the chance constraint needs at the lower bound
// stays within a 120 m drop-back.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/scenario/scenario.h"
#include "sim/studies/random_roads.h"

namespace fasp::sim {

enum class SpaceScale { kLinear, kLog };

/// One parameter of a space: a number range, or a list of choices (text as in TOML:
/// "true", "false", or a name such as "van", "patch").
struct SpaceDimension {
  std::string name;
  bool choice = false;
  double lo = 0.0, hi = 0.0;
  SpaceScale scale = SpaceScale::kLinear;
  std::vector<std::string> choices;
  /// The space file named it (false: the parameter's default).
  bool from_file = false;
  bool fixed() const { return choice ? choices.size() == 1 : lo == hi; }
};

struct FalsifySpace {
  Mode mode = Mode::kAeb;
  std::string name, description;
  /// Where it was read from (for messages and falsify.json) and its text.
  std::string source_path, source_text;
  /// Every parameter of the mode, in the order of the parameter table (FalsifyParameterNames).
  std::vector<SpaceDimension> dimensions;
  /// Indices of the dimensions that are not fixed.
  std::vector<int> Free() const;
  /// The dimension called `name`; throws std::out_of_range.
  const SpaceDimension& Dimension(const std::string& name) const;
};

/// A point of the box: per dimension, u in [0, 1] for a number, the choice index for a choice
/// (both held as doubles; fixed dimensions hold 0).
struct SpacePoint {
  std::vector<double> u;
};

/// The decoded parameters of a point in the file's units, rounded to the precision the
/// scenario file is written with (so the values here are the values the road runs with).
struct FalsifyRoad {
  Mode mode = Mode::kAeb;
  double risk = 0.1;
  double lower = 0.6, friction_width = 0.4;
  bool spatially_uniform = false;
  double length_scale_m = 15.0;
  std::string transitions = "none";  // "none", "step", "patch"
  double second_lower = 0.2, second_width = 0.2;
  double transition_at_m = 0.0, transition_width_m = 2.0, patch_length_m = 10.0;
  bool camera = false;
  double camera_view_m = 100.0, camera_confidence = 0.8;
  std::string vehicle;  // "" the built-in vehicle
  double initial_speed_kph = 60.0;
  // AEB
  double ref_speed_ratio = 1.2, stop_distance_m = 30.0;
  // ACC
  double lead_speed_drop_kph = 10.0, initial_gap_m = 50.0, lead_brake_at_m = 175.0;
};

/// The parameter names of a mode, in table order (the columns of search.csv).
std::vector<std::string> FalsifyParameterNames(Mode mode);
/// Every parameter of both modes with its unit, allowed range, default and meaning, one
/// Markdown table row each (docs/falsify.md holds them; a test keeps the two in step).
std::vector<std::string> FalsifyParameterDocRows();

/// Reads and validates a space file. Throws ScenarioError ("file:line:column: key
/// 'parameters.x': ...") for bad input: unknown tables or keys, wrong types, an empty range
/// (lo >= hi), a range outside the parameter's allowed range, an empty or repeated choice
/// list, a vehicle that cannot be found (looked up as scenario files do, with `read`).
FalsifySpace LoadFalsifySpace(const std::filesystem::path& path, const ReadOptions& read = {});
FalsifySpace ParseFalsifySpace(const std::string& text, const std::string& source_name,
                               const ReadOptions& read = {});

/// The value of dimension `i` at `point`: the number (number dimensions) or the choice index.
double DimensionValue(const SpaceDimension& d, double u);
/// The parameters at `point`.
FalsifyRoad DecodePoint(const FalsifySpace& space, const SpacePoint& point);
/// The parameter values as text, in FalsifyParameterNames order (numbers as the shortest
/// text that reads back, choices as written in the space file).
std::vector<std::string> ParameterValueTexts(const FalsifySpace& space, const FalsifyRoad& road);

/// The feasible road of the parameters (stem and description filled, one controller.risk).
RandomRoad BuildFalsifyRoad(const FalsifyRoad& road, const std::string& stem);

}  // namespace fasp::sim
