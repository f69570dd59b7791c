// Sensitivity of the ACC hit rate to a parameter the paper does not give (issue 12 §3):
// hit rate against the parameter value, one series per scenario row, Wilson 95 % error
// bars, the chosen value marked by a vertical line and the prescribed risk by a
// horizontal one. Reads only the numbers it is given; writes one PNG atomically.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace fasp::render {

struct SensitivitySeries {
  std::string label;
  std::vector<double> value;     // parameter values (x)
  std::vector<double> hit_rate;  // [-]
  std::vector<double> ci95_low, ci95_high;
};

struct SensitivityPlot {
  std::string title;
  std::string x_label;
  /// The value the scenario files use (marked); NaN for none.
  double chosen = 0.0;
  /// α_T (marked); NaN for none.
  double risk = 0.0;
  std::vector<SensitivitySeries> series;
};

/// Throws std::invalid_argument for an empty plot or series of unequal lengths.
void DrawSensitivityFigure(const SensitivityPlot& plot, const std::filesystem::path& png);

}  // namespace fasp::render
