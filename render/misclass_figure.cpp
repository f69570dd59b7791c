// Misclassification figure: panels two to a row, P(true class) in [0, 1] against position.
#include "render/misclass_figure.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "render/figure.h"
#include "render/renderer.h"

namespace fasp::render {

void DrawClassTraceFigure(const std::vector<ClassTracePanel>& panels, const std::string& title,
                          const std::filesystem::path& png) {
  if (panels.empty()) throw std::invalid_argument("DrawClassTraceFigure: no panels");
  FigureOptions fo;
  fo.supersample = 2;
  fo.theme = Theme::Paper();
  // Two panels per row.
  const int n = static_cast<int>(panels.size());
  const int cols = std::min(n, 2), rows = (n + 1) / 2;
  Figure f(760 * cols, 40 + 660 * rows, fo);
  f.SetTitle(title);
  for (int i = 0; i < n; ++i) {
    const ClassTracePanel& p = panels[static_cast<std::size_t>(i)];
    const float left = 8.0f + 760.0f * (i % 2), top = 40.0f + 660.0f * (i / 2);
    Axes& a = f.AddAxes(PixelRect{left, top, left + 744.0f, top + 652.0f});
    double x0 = 1e300, x1 = -1e300;
    bool said_correct = false, said_wrong = false;
    for (const ClassTraceLine& l : p.lines) {
      if (l.position_m.empty()) continue;
      x0 = std::min(x0, l.position_m.front());
      x1 = std::max(x1, l.position_m.back());
      std::string label;
      if (l.correct && !said_correct) label = "true class = the stated one (damp)", said_correct = true;
      if (!l.correct && !said_wrong) label = "true class = the alternative (ice)", said_wrong = true;
      a.Line(l.position_m, l.probability,
             LineStyle{.color = l.correct ? palette::kBlue : palette::kRed,
                       .width_px = 2.0f,
                       .dash = l.correct ? Dash::kSolid : Dash::kDashed,
                       .label = label});
    }
    if (!(x1 > x0)) x0 = 0.0, x1 = 1.0;
    if (std::isfinite(p.marker_m))
      a.VLine(p.marker_m, LineStyle{.color = palette::kGrey, .dash = Dash::kDotted});
    a.SetXLimits(x0, x1).SetYLimits(-0.02, 1.02);
    a.SetXLabel("ego position s [m] (dotted: braking starts)").SetYLabel("P(true class | observations)");
    a.SetTitle(p.title);
    a.SetGrid(true, true);
    a.Legend(LegendOptions{.corner = Corner::kLowerRight});
  }
  thread_local Renderer renderer;
  renderer.RenderToFile(f, png);
}

}  // namespace fasp::render
