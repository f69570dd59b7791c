// Wiring of `fasp paper` and `fasp figures`: the Table I/II/IV sweeps, the figure set,
// video frames of one hit and one safe run of each mode, provenance and the report.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/monte_carlo.h"

namespace fasp::app {

struct PaperOptions {
  int runs = 1000;
  std::uint64_t seed = 1;
  int jobs = 0;
  std::string solver;  // "" = each scenario's controller.solver
  std::filesystem::path assets_dir;
  std::filesystem::path out_dir;
  bool frames = true;
  double fps = 30.0;
  std::string command_line;
  /// Runs per road and risk of the calibration suite (assets/calibration, issue 11); capped
  /// at `runs`; 0 skips the suite. 100 in the main job (issue 15 §4: the suite, 21 roads ×
  /// 4 risks, was a third of `make run`'s CPU at 200): per row a smoke check, pooled over
  /// the roads 1,700 AEB and 400 ACC runs per risk; `fasp calibrate --runs 1000` is the
  /// full check (docs/calibration.md).
  int calibration_runs = 100;
  /// Runs per row of the RSS-baseline readings table (issue 12 §2: sensitivity rows beside
  /// Table IV, whose own baseline row keeps `runs`); capped at `runs`. 200: the readings
  /// differ by tens of points (≈1 % against 96–100 %), which 200 runs resolve.
  int readings_runs = 200;
  /// Also run the suite under the paper's literal braking scheme (calibration_paper/).
  bool calibration_paper = false;
  /// A previous run's output folder to compare the report with ("" = none).
  std::filesystem::path baseline_dir;
  /// Batches already run by this job (RunPaper sets it): a table row or sensitivity point
  /// that is the same batch as an earlier one takes its runs instead of running them again
  /// (sim::RunCache; Table IV's baseline is a row of the RSS readings, the sensitivity's
  /// points at the chosen values are Table II rows). nullptr: run everything.
  sim::RunCache* reuse = nullptr;
};

/// Runs one table sweep (`scenario_file` under assets_dir/scenarios) into out_dir/<table>.
/// Returns false when interrupted.
bool RunTable(const PaperOptions& o, const std::string& table, const std::string& scenario_file);

/// Figures into out_dir/figures (with figures.json) from the tables already in out_dir.
void MakeFigures(const PaperOptions& o);

/// Frame sequences into out_dir/frames/<name>/ (with frames.json).
void MakeFrames(const PaperOptions& o);

/// Everything, then the report; returns the process exit status.
int RunPaper(const PaperOptions& options);

}  // namespace fasp::app
