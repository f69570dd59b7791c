// The calibration suite: does the hit rate stay within the prescribed risk on
// every road, not only on the paper's? A suite is a folder of scenario files (each usually
// sweeping controller.risk); every combination of every file is run as a Monte Carlo batch
// and compared with its risk α: the promise holds when the hit rate is not above α beyond
// Monte Carlo error (hit rate <= α + 3 sqrt(α(1−α)/N)), and a uniform road is needlessly
// conservative when the hit rate is below 0.3 α by more than that error.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "controller/supervisor.h"
#include "sim/batch/monte_carlo.h"

namespace fasp::sim {

struct CalibrationOptions {
  McOptions mc;
  /// Overrides controller.braking_model of every file when set.
  std::optional<controller::BrakingModel> braking_model;
  /// Overrides controller.solver of every file when non-empty.
  std::string solver;
  /// What must match for mc.resume to continue a suite in out_dir (the command's options and
  /// the build): recorded in out_dir/calibration.resume.json when a suite starts, with each
  /// batch folder as it finishes; removed when the suite is done.
  std::string resume_identity;
};

struct CalibrationRow {
  std::string road;   // file stem
  std::string name;   // scenario.name
  std::string label;  // sweep label
  std::string mode;   // "aeb" / "acc"
  bool spatially_uniform = false;
  std::string braking_model;
  double risk = 0.0;
  long runs = 0, hits = 0;
  double hit_rate = 0.0, ci95_low = 0.0, ci95_high = 0.0;
  long friction_events = 0, hits_friction = 0, hits_controller = 0;
  /// AEB: mean pre-braking speed [km/h]; ACC: mean gap when the lead brakes [m].
  double pre_braking = 0.0;
  long solver_failures = 0, fallback_steps = 0;
  /// α + 3 sqrt(α(1−α)/N): the largest hit rate consistent with the promise.
  double upper_tolerance = 0.0;
  /// The promise holds: hit_rate <= upper_tolerance.
  bool holds = false;
  /// Uniform roads only: hit_rate < 0.3 α − 3 sqrt(α(1−α)/N) (needless conservatism).
  bool too_conservative = false;
};

struct CalibrationResult {
  std::vector<CalibrationRow> rows;
  double wall_time_s = 0.0;
  bool interrupted = false;
};

/// The scenario files of a suite folder (*.toml), sorted by name, then, with
/// with_regression, those of its `regression/` subfolder (roads where a braking model was
/// once measured above α, kept so that it stays fixed), sorted by name. Throws
/// ScenarioError when the folder is missing or holds none.
std::vector<std::filesystem::path> SuiteFiles(const std::filesystem::path& suite_dir,
                                              bool with_regression = true);

/// Runs every file into out_dir/<stem>/ (RunSweep, or RunMonteCarlo for a file without
/// sweeps) and writes out_dir/calibration.csv and calibration.json (results only) and
/// calibration_timing.json.
CalibrationResult RunCalibration(const std::vector<std::filesystem::path>& files,
                                 const CalibrationOptions& options, const std::filesystem::path& out_dir);

/// The row of one batch summary (summary.json of RunMonteCarlo).
CalibrationRow CalibrationRowFrom(const std::string& road, const Scenario& scenario,
                                  const results::McSummary& summary);

/// calibration.csv text and the JSON form of the rows.
std::string CalibrationCsv(const std::vector<CalibrationRow>& rows);
nlohmann::ordered_json CalibrationJson(const std::vector<CalibrationRow>& rows);
/// Reads calibration.json back (for the report); throws std::runtime_error when malformed.
std::vector<CalibrationRow> CalibrationRowsFromJson(const nlohmann::json& j);

}  // namespace fasp::sim
