// Report section "Calibration across roads": the calibration suite written by
// `fasp calibrate` / `fasp paper` into calibration/ (calibration.json, calibration_timing.json,
// calibration.png), and, when present, the same suite under the paper's literal braking
// scheme in calibration_paper/ beside it. Internal to reports/.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "reports/report.h"
#include "reports/wilson.h"

namespace fasp::reports::internal {

/// The rows of one mode and risk of the calibration suite pooled over its roads (the
/// section's "Pooled over the roads" table; its paragraph gives the method).
struct CalibrationPool {
  std::string mode;
  double risk = 0.0;
  long roads = 0, runs = 0, hits = 0;
  /// The design effect (>= 1) when every road's runs.csv was read (measured), else 1.
  double deff = 1.0;
  bool deff_measured = false;
  /// Every row's runs.csv was read, all of one length (else independence is assumed).
  bool paired = true;
  double rate = 0.0;
  Interval ci;
  double tolerance = 0.0;
  bool holds = true;
};

/// calibration/calibration.json of the run: its "rows" array, or null when the run has no
/// such file or it is corrupt.
nlohmann::json CalibrationRows(const ReportInputs& in);

/// The pools of `rows` (calibration.json's), in (mode, risk) order; suite_dir holds the roads'
/// folders with their runs.csv.
std::vector<CalibrationPool> PoolCalibration(const nlohmann::json& rows,
                                             const std::filesystem::path& suite_dir);

/// <section id="calibration">; a short note when the run has no calibration/ folder.
void RenderCalibrationSection(std::ostringstream& o, const ReportInputs& in);

/// The files the section links (relative to the input folder), for copying.
std::vector<std::string> CalibrationFiles(const ReportInputs& in);

}  // namespace fasp::reports::internal
