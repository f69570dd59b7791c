// Low-risk figure (see low_risk_figure.h): decades on both axes, estimates of 0 drawn at the
// floor with open markers.
#include "render/low_risk_figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "render/figure.h"
#include "render/renderer.h"

namespace fasp::render {
namespace {

std::string Power(double decade) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "1e%d", static_cast<int>(std::lround(decade)));
  return buf;
}

}  // namespace

void DrawLowRiskFigure(const std::vector<LowRiskPoint>& points, const std::string& title,
                       const std::filesystem::path& png) {
  if (points.empty()) throw std::invalid_argument("DrawLowRiskFigure: no points");
  double risk_min = 1.0, risk_max = 0.0, p_min = 1.0;
  std::map<std::string, std::vector<const LowRiskPoint*>> roads;
  for (const LowRiskPoint& q : points) {
    roads[q.road].push_back(&q);
    risk_min = std::min(risk_min, q.risk);
    risk_max = std::max(risk_max, q.risk);
    if (q.lo > 0.0) p_min = std::min(p_min, q.lo);
    if (q.p > 0.0) p_min = std::min(p_min, q.p);
  }
  const double x0 = std::floor(std::log10(risk_min)) - 0.3, x1 = std::ceil(std::log10(risk_max)) + 0.3;
  const double floor_decade = std::min(x0, std::floor(std::log10(p_min)) - 0.5);
  const double y0 = floor_decade - 0.2, y1 = std::max(0.0, x1);
  auto L = [&](double p) { return p > 0.0 ? std::max(std::log10(p), floor_decade) : floor_decade; };

  FigureOptions fo;
  fo.supersample = 2;
  fo.theme = Theme::Paper();
  Figure f(1400, 1000, fo);
  Axes& a = f.AddAxes(PixelRect{8, 8, 1392, 992});
  {
    const double xs[] = {x0, x1};
    const double ys[] = {x0, x1};
    a.Line(xs, ys,
           LineStyle{.color = palette::kGrey,
                     .width_px = 2.0f,
                     .dash = Dash::kDashed,
                     .label = "identity (hit probability = α)"});
  }
  const Color colors[] = {palette::kBlue,   palette::kRed,      palette::kGreen,  palette::kPurple,
                          palette::kOrange, palette::kDarkBlue, palette::kDarkRed};
  int k = 0;
  for (auto& [road, list] : roads) {
    std::sort(list.begin(), list.end(),
              [](const LowRiskPoint* a, const LowRiskPoint* b) { return a->risk < b->risk; });
    const Color c = colors[k % 7];
    const double jitter = roads.size() > 1 ? 0.12 * (k / static_cast<double>(roads.size() - 1) - 0.5) : 0.0;
    std::vector<double> x, y, lo, hi, zx, zy;
    for (const LowRiskPoint* q : list) {
      x.push_back(std::log10(q->risk) + jitter);
      y.push_back(L(q->p));
      lo.push_back(L(q->lo));
      hi.push_back(L(q->hi));
      if (q->p <= 0.0) {
        zx.push_back(x.back());
        zy.push_back(y.back());
      }
    }
    a.Line(x, y, LineStyle{.color = c.WithAlpha(0.7), .width_px = 1.5f, .label = road});
    a.ErrorBars(x, lo, hi, LineStyle{.color = c.WithAlpha(0.7), .width_px = 1.5f}, 4.0f);
    a.Scatter(x, y, MarkerStyle{.shape = MarkerShape::kCircle, .size_px = 9.0f, .color = c, .filled = true});
    if (!zx.empty())
      a.Scatter(zx, zy,
                MarkerStyle{.shape = MarkerShape::kCircle, .size_px = 12.0f, .color = c, .filled = false});
    ++k;
  }
  std::vector<double> xt, yt;
  std::vector<std::string> xl, yl;
  for (double d = std::ceil(x0); d <= x1; d += 1.0) {
    xt.push_back(d);
    xl.push_back(Power(d));
  }
  for (double d = std::ceil(y0); d <= y1; d += 1.0) {
    yt.push_back(d);
    yl.push_back(d <= floor_decade + 1e-9 ? "0 / " + Power(d) : Power(d));
  }
  a.SetXLimits(x0, x1).SetYLimits(y0, y1);
  a.SetXTicks(xt, xl).SetYTicks(yt, yl);
  a.SetXLabel("prescribed risk α (log scale; roads spread sideways)")
      .SetYLabel("estimated hit probability, 95 % interval (log scale; 0 drawn at the floor, open)");
  a.SetTitle(title);
  a.Legend(LegendOptions{.corner = Corner::kUpperLeft});
  thread_local Renderer renderer;
  renderer.RenderToFile(f, png);
}

}  // namespace fasp::render
