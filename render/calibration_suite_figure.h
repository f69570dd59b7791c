// The calibration-suite figure: hit rate against prescribed risk for every road
// of the suite (one marker per road and risk, 95 % Wilson intervals), the identity line and
// the Monte Carlo tolerance α + 3 sqrt(α(1−α)/N) the promise is judged against.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace fasp::render {

/// Points from scene::BuildCalibrationSuitePoints. Throws std::invalid_argument when rows is
/// empty; RenderError on output failures.
void DrawCalibrationSuiteFigure(const std::vector<scene::CalibrationSuitePoint>& rows,
                                const std::string& title, const std::filesystem::path& png);

}  // namespace fasp::render
