// Wiring of `fasp paper` and `fasp figures`: the Table I/II/IV sweeps, the figure set,
// video frames of one hit and one safe run of each mode, provenance and the report.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/batch/monte_carlo.h"

namespace fasp::app {

struct PaperOptions {
  int runs = 1000;
  std::uint64_t seed = 1;
  int jobs = 0;
  std::string solver;  // "" = each scenario's controller.solver
  std::filesystem::path assets_dir;
  std::filesystem::path out_dir;
  bool frames = true;
  /// Frames per second of the video-frame sequences. 25 (assumption: the PAL video rate;
  /// a sixth fewer frames to render and encode than 30 keeps the job within its 60 s).
  double fps = 25.0;
  std::string command_line;
  /// Runs per road and risk of the calibration suite (assets/calibration); capped
  /// at `runs`; 0 skips the suite. 30 in the main job (the suite, 21 roads × 4 risks, is a
  /// large share of `make run`'s CPU; docs/build_and_speed_notes.md): per row a smoke check,
  /// pooled over the roads in the report (510 AEB and 120 ACC runs per risk, with the design
  /// effect of their shared seeds); `fasp calibrate --runs 1000` is the full check
  /// (docs/calibration.md).
  int calibration_runs = 30;
  /// Runs per row of the RSS-baseline readings table (sensitivity rows beside
  /// Table IV); capped at `runs`. The row of Table IV's own reading is Table IV's batch,
  /// taken whole (`runs` runs) in one process. 200 (assumption, to keep the paper job
  /// short): the literal readings hit in nearly every run and the unclipped ones in about one
  /// run in a hundred (docs/rss_baseline.md); at 200 runs their Wilson intervals are far
  /// apart, but the two unclipped readings are not told from each other or from the paper's
  /// 0.6 % (docs/build_and_speed_notes.md).
  int readings_runs = 200;
  /// Final-stage runs of each low-risk estimate (paper_rare_event.h; half as many per
  /// cross-entropy level), capped at max(100, runs); 0 skips the stage. 150 (assumption:
  /// the stage's 2 estimates then cost little of the job at a large relative error, a smoke
  /// check; `fasp rare-event` is the measurement; docs/build_and_speed_notes.md).
  int rare_event_runs = 150;
  /// Runs per row of Table II under the shared-road lead model (table2_shared_road/); capped
  /// at `runs`; 0 skips it and the figure below. 50 (assumption: a smoke check; the full
  /// measurement is `fasp mc --runs 1000` of the same file, docs/acc_shared_road.md).
  int shared_road_runs = 50;
  /// Runs per point of the shared-road side of the ACC lead-model figure on the suite's ACC
  /// roads (4 roads × 4 risks), whose upper side is the calibration stage's batches; capped
  /// at `runs`; 0 skips the figure. 25 (assumption: with the Table II rows the job gets ~2 s
  /// longer on 2 cores; `fasp acc-study --runs 1000` is the full figure).
  int shared_road_figure_runs = 25;
  /// A batch this job has already run with more runs is taken whole (sim::McOptions::
  /// reuse_whole_batch); RunPaper sets it for the readings table.
  bool reuse_whole_batches = false;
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
