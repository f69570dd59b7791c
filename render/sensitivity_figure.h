// Sensitivity of the ACC hit rate to a parameter the paper does not give, in
// two panels over the parameter value: (a) the hit rate of each series with Wilson 95 %
// error bars, the chosen value marked by a vertical line and the prescribed risk by a
// horizontal one; (b) the paired difference of each series from its own point at the
// chosen value (the same seeds, run k against run k) with its 95 % interval, and zero.
// Reads only the numbers it is given; writes one PNG atomically.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "render/figure.h"

namespace fasp::render {

struct SensitivitySeries {
  std::string label;
  std::vector<double> value;     // parameter values (x)
  std::vector<double> hit_rate;  // [-]
  std::vector<double> ci95_low, ci95_high;
  /// Panel (b): hit rate minus the hit rate at the chosen value over the same runs [-] and
  /// its 95 % interval, one per value (0 with a zero-width interval at the chosen value).
  /// Empty: the series is not drawn in (b) (a reference run once, independent of the
  /// parameter).
  std::vector<double> difference, difference_low, difference_high;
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

/// The figure (axes 0: hit rate, axes 1: paired difference). Throws std::invalid_argument
/// for an empty plot or series of unequal lengths.
Figure SensitivityFigure(const SensitivityPlot& plot);

/// SensitivityFigure written to `png`.
void DrawSensitivityFigure(const SensitivityPlot& plot, const std::filesystem::path& png);

}  // namespace fasp::render
