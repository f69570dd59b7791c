// Hit rate and paired difference against an unstated parameter (see sensitivity_figure.h).
#include "render/sensitivity_figure.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "render/renderer.h"

namespace fasp::render {

Figure SensitivityFigure(const SensitivityPlot& plot) {
  if (plot.series.empty()) throw std::invalid_argument("SensitivityFigure: no series");
  double x_lo = INFINITY, x_hi = -INFINITY, top = 0.0, d_lo = 0.0, d_hi = 0.0;
  for (const auto& s : plot.series) {
    const std::size_t n = s.value.size();
    if (n == 0 || s.hit_rate.size() != n || s.ci95_low.size() != n || s.ci95_high.size() != n) {
      throw std::invalid_argument("SensitivityFigure: series \"" + s.label +
                                  "\" is empty or its columns differ in length");
    }
    const std::size_t nd = s.difference.size();
    if ((nd != 0 && nd != n) || s.difference_low.size() != nd || s.difference_high.size() != nd) {
      throw std::invalid_argument("SensitivityFigure: series \"" + s.label +
                                  "\": the difference columns must be empty or one per value");
    }
    for (std::size_t i = 0; i < n; ++i) {
      x_lo = std::min(x_lo, s.value[i]);
      x_hi = std::max(x_hi, s.value[i]);
      top = std::max(top, s.ci95_high[i]);
    }
    for (std::size_t i = 0; i < nd; ++i) {
      if (std::isfinite(s.difference_low[i])) d_lo = std::min(d_lo, s.difference_low[i]);
      if (std::isfinite(s.difference_high[i])) d_hi = std::max(d_hi, s.difference_high[i]);
    }
  }
  if (std::isfinite(plot.chosen)) {
    x_lo = std::min(x_lo, plot.chosen);
    x_hi = std::max(x_hi, plot.chosen);
  }
  if (std::isfinite(plot.risk)) top = std::max(top, plot.risk);
  top = std::min(1.0, std::max(0.05, top * 1.1));
  // The difference axis: symmetric enough to show zero with room, at least ±0.05.
  const double d_pad = 0.1 * std::max(0.05, d_hi - d_lo);
  d_lo = std::min(-0.05, d_lo - d_pad);
  d_hi = std::max(0.05, d_hi + d_pad);
  const double span = x_hi > x_lo ? x_hi - x_lo : std::max(1.0, std::fabs(x_lo));
  FigureOptions fo;
  fo.supersample = 2;
  fo.theme = Theme::Paper();
  Figure f(1200, 1200, fo);
  Axes& a = f.AddAxes(PixelRect{8, 8, 1192, 700});
  Axes& b = f.AddAxes(PixelRect{8, 712, 1192, 1192});
  const Color colors[] = {palette::kBlue, palette::kRed, palette::kGreen, palette::kPurple, palette::kOrange};
  const MarkerShape shapes[] = {MarkerShape::kCircle, MarkerShape::kSquare, MarkerShape::kTriangle,
                                MarkerShape::kDiamond, MarkerShape::kCross};
  if (std::isfinite(plot.risk)) {
    a.HLine(plot.risk, LineStyle{.color = palette::kGrey,
                                 .width_px = 2.0f,
                                 .dash = Dash::kDashed,
                                 .label = "prescribed risk α_T"});
  }
  b.HLine(0.0, LineStyle{.color = palette::kGrey, .width_px = 2.0f});
  if (std::isfinite(plot.chosen)) {
    a.VLine(plot.chosen, LineStyle{.color = palette::kText,
                                   .width_px = 1.5f,
                                   .dash = Dash::kDotted,
                                   .label = "value used in the tables"});
    b.VLine(plot.chosen, LineStyle{.color = palette::kText, .width_px = 1.5f, .dash = Dash::kDotted});
  }
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const auto& s = plot.series[k];
    const Color c = colors[k % 5];
    // Series side by side (±0.8 % of the span) so that their error bars do not cover each other.
    std::vector<double> x = s.value;
    const double shift =
        (static_cast<double>(k) - 0.5 * static_cast<double>(plot.series.size() - 1)) * 0.008 * span;
    for (double& v : x) v += shift;
    a.Line(x, s.hit_rate, LineStyle{.color = c, .width_px = 2.0f});
    a.ErrorBars(x, s.ci95_low, s.ci95_high, LineStyle{.color = c, .width_px = 1.5f}, 5.0f);
    a.Scatter(x, s.hit_rate,
              MarkerStyle{.shape = shapes[k % 5], .size_px = 11.0f, .color = c, .label = s.label});
    if (!s.difference.empty()) {
      b.Line(x, s.difference, LineStyle{.color = c, .width_px = 2.0f});
      b.ErrorBars(x, s.difference_low, s.difference_high, LineStyle{.color = c, .width_px = 1.5f}, 5.0f);
      b.Scatter(x, s.difference, MarkerStyle{.shape = shapes[k % 5], .size_px = 11.0f, .color = c});
    }
  }
  a.SetXLimits(x_lo - 0.06 * span, x_hi + 0.06 * span).SetYLimits(-0.02 * top, top);
  a.SetYLabel("hit rate [−]").SetTitle(plot.title).SetPanelLabel("(a)");
  a.Legend(LegendOptions{.corner = Corner::kBest});
  b.SetXLimits(x_lo - 0.06 * span, x_hi + 0.06 * span).SetYLimits(d_lo, d_hi);
  b.SetXLabel(plot.x_label).SetYLabel("Δ hit rate vs the tables' value [−]").SetPanelLabel("(b)");
  b.SetTitle("paired difference over the same runs, 95 % score interval");
  return f;
}

void DrawSensitivityFigure(const SensitivityPlot& plot, const std::filesystem::path& png) {
  Figure f = SensitivityFigure(plot);
  thread_local Renderer renderer;
  renderer.RenderToFile(f, png);
}

}  // namespace fasp::render
