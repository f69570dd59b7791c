// Report section of issue 11, "Calibration across roads": the calibration suite written by
// `fasp calibrate` / `fasp paper` into calibration/ (calibration.json, calibration_timing.json,
// calibration.png), and, when present, the same suite under the paper's literal braking
// scheme in calibration_paper/ beside it. Internal to reports/.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "reports/report.h"

namespace fasp::reports::internal {

/// <section id="calibration">; a short note when the run has no calibration/ folder.
void RenderCalibrationSection(std::ostringstream& o, const ReportInputs& in);

/// The files the section links (relative to the input folder), for copying.
std::vector<std::string> CalibrationFiles(const ReportInputs& in);

}  // namespace fasp::reports::internal
