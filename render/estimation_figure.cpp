// Prior and posterior bands along the road as a run goes (see estimation_figure.h).
#include "render/estimation_figure.h"

#include <cstdio>
#include <stdexcept>

#include "render/figure.h"
#include "render/renderer.h"
#include "render/scene_draw_internal.h"

namespace fasp::render {

using internal::Draw;

void DrawEstimationFigure(const scene::EstimationScene& sc, const std::filesystem::path& png) {
  if (sc.panels.empty()) throw std::invalid_argument("DrawEstimationFigure: no panels");
  const int n = static_cast<int>(sc.panels.size());
  FigureOptions fo;
  fo.supersample = 2;
  fo.theme = Theme::Paper();
  Figure f(1600, 80 + 300 * n, fo);
  f.SetTitle(sc.title);
  auto cells = f.Subplots(n, 1, GridSpec{.hspace_px = 40.0f});
  for (int j = 0; j < n; ++j) {
    const scene::EstimationPanel& p = sc.panels[static_cast<std::size_t>(j)];
    Axes& a = *cells[static_cast<std::size_t>(j)];
    const bool first = j == 0;
    char label[128];
    std::snprintf(label, sizeof label, "prior bounds (risk %.0f %%)", 100.0 * p.prior.level);
    Draw(a, p.prior, FillStyle{.color = palette::kGrey.WithAlpha(0.45), .label = first ? label : ""});
    std::snprintf(label, sizeof label, "posterior bounds (risk %.0f %%)", 100.0 * p.posterior.level);
    Draw(a, p.posterior, FillStyle{.color = palette::kBlue.WithAlpha(0.30), .label = first ? label : ""});
    Draw(a, p.posterior_mean,
         LineStyle{.color = palette::kBlue, .width_px = 2.0f, .label = first ? "posterior mean" : ""});
    Draw(a, p.truth, LineStyle{.color = palette::kBlack, .width_px = 1.5f, .label = first ? "true μ" : ""});
    struct Kind {
      const scene::Markers* m;
      const char* label;
      Color color;
      MarkerShape shape;
    };
    const Kind kinds[] = {
        {&p.abs, "ABS observation ± 2σ", palette::kRed, MarkerShape::kCircle},
        {&p.slip_slope, "slip-slope observation ± 2σ", palette::kGreen, MarkerShape::kTriangle},
        {&p.reports, "fleet report ± 2σ", palette::kPurple, MarkerShape::kDiamond}};
    for (const Kind& k : kinds) {
      if (k.m->size() == 0) continue;
      a.ErrorBars(k.m->x, k.m->lower, k.m->upper,
                  LineStyle{.color = k.color.WithAlpha(0.6), .width_px = 1.0f}, 3.0f);
      a.Scatter(k.m->x, k.m->y,
                MarkerStyle{.shape = k.shape, .size_px = 6.0f, .color = k.color, .label = k.label});
    }
    a.VLine(p.ego_m, LineStyle{.color = palette::kOrange,
                               .width_px = 2.0f,
                               .dash = Dash::kDashed,
                               .label = first ? "ego position" : ""});
    char title[160];
    std::snprintf(title, sizeof title, "t = %.2f s, ego at %.1f m, %d observation%s", p.time_s, p.ego_m,
                  p.observation_count, p.observation_count == 1 ? "" : "s");
    a.SetXLimits(sc.x.min, sc.x.max)
        .SetYLimits(sc.y.min, sc.y.max)
        .SetTitle(title)
        .SetYLabel("friction μ [−]");
    if (j == n - 1) a.SetXLabel("position s [m]");
    a.Legend(LegendOptions{.corner = Corner::kBest, .columns = 2});
  }
  thread_local Renderer renderer;
  renderer.RenderToFile(f, png);
}

}  // namespace fasp::render
