// Worst-road search figure (see falsify_figure.h).
#include "render/falsify_figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "render/figure.h"
#include "render/renderer.h"

namespace fasp::render {
namespace {

const Color kSeriesColors[] = {palette::kBlue, palette::kRed, palette::kGreen, palette::kPurple};
const MarkerShape kSeriesShapes[] = {MarkerShape::kCircle, MarkerShape::kSquare, MarkerShape::kTriangle,
                                     MarkerShape::kDiamond};

}  // namespace

void DrawFalsifySearchFigure(const std::vector<SearchTraceSeries>& series, const std::string& title,
                             const std::filesystem::path& png) {
  if (series.empty()) throw std::invalid_argument("DrawFalsifySearchFigure: no series");
  // The objective is a ratio (hit rate over α): a log axis, drawn as log10 with labelled ticks.
  auto ok = [](double v) { return std::isfinite(v) && v > 0.0; };
  double runs_max = 1.0, lo = 1.0, hi = 1.0, best_lo = 1.0;
  for (const SearchTraceSeries& s : series) {
    if (s.runs.size() != s.objective.size()) {
      throw std::invalid_argument("DrawFalsifySearchFigure: series '" + s.label + "' has " +
                                  std::to_string(s.runs.size()) + " run counts and " +
                                  std::to_string(s.objective.size()) + " objectives");
    }
    bool first = true;
    for (std::size_t i = 0; i < s.runs.size(); ++i) {
      runs_max = std::max(runs_max, s.runs[i]);
      if (!ok(s.objective[i])) continue;
      lo = std::min(lo, s.objective[i]);
      hi = std::max(hi, s.objective[i]);
      if (first) best_lo = std::min(best_lo, s.objective[i]);
      first = false;
    }
  }
  const double y0 = std::log10(lo) - 0.08, y1 = std::log10(hi) + 0.08;
  const double b0 = std::log10(best_lo) - 0.08;
  std::vector<double> ticks;
  std::vector<std::string> labels;
  for (int e = -4; e <= 6; ++e) {
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, e);
      const double l = std::log10(v);
      if (l < y0 - 1e-9 || l > y1 + 1e-9) continue;
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", v);
      ticks.push_back(l);
      labels.emplace_back(buf);
    }
  }

  FigureOptions fo;
  fo.supersample = 2;
  fo.theme = Theme::Paper();
  Figure f(1600, 1200, fo);
  f.SetTitle(title);
  auto cells = f.Subplots(2, 1, GridSpec{.hspace_px = 50.0f});
  Axes& best = *cells[0];
  Axes& all = *cells[1];
  for (Axes* a : {&best, &all}) {
    a->HLine(0.0, LineStyle{.color = palette::kGrey,
                            .width_px = 2.0f,
                            .dash = Dash::kDashed,
                            .label = a == &best ? "1: the hit rate equals the risk α" : ""});
  }
  for (std::size_t k = 0; k < series.size(); ++k) {
    const SearchTraceSeries& s = series[k];
    const Color c = kSeriesColors[k % std::size(kSeriesColors)];
    // Best so far as a step line: flat until the next improvement.
    std::vector<double> bx, by;
    double so_far = 0.0;
    for (std::size_t i = 0; i < s.runs.size(); ++i) {
      if (!(ok(s.objective[i]) && s.objective[i] > so_far)) continue;
      if (!bx.empty()) {
        bx.push_back(s.runs[i]);
        by.push_back(std::log10(so_far));
      }
      so_far = s.objective[i];
      bx.push_back(s.runs[i]);
      by.push_back(std::log10(so_far));
    }
    if (!bx.empty()) {
      bx.push_back(s.runs.back());
      by.push_back(std::log10(so_far));
    }
    best.Line(bx, by, LineStyle{.color = c, .width_px = 2.5f, .label = s.label});
    std::vector<double> x, y;
    for (std::size_t i = 0; i < s.runs.size(); ++i) {
      if (!ok(s.objective[i])) continue;
      x.push_back(s.runs[i]);
      y.push_back(std::log10(s.objective[i]));
    }
    all.Scatter(x, y,
                MarkerStyle{.shape = kSeriesShapes[k % std::size(kSeriesShapes)],
                            .size_px = 6.0f,
                            .color = c.WithAlpha(0.7),
                            .label = s.label});
  }
  best.SetTitle("worst road found so far").SetYLabel("objective (h + α) / ((n + 1) α)");
  all.SetTitle("every candidate")
      .SetYLabel("objective (log scale)")
      .SetXLabel("closed-loop runs spent by the search");
  best.SetXLimits(0.0, runs_max).SetYLimits(std::min(b0, -0.08), y1);
  all.SetXLimits(0.0, runs_max).SetYLimits(y0, y1);
  for (Axes* a : {&best, &all}) {
    std::vector<double> t;
    std::vector<std::string> l;
    const Limits lim = a == &best ? Limits{std::min(b0, -0.08), y1} : Limits{y0, y1};
    for (std::size_t i = 0; i < ticks.size(); ++i) {
      if (ticks[i] >= lim.lo - 1e-9 && ticks[i] <= lim.hi + 1e-9) {
        t.push_back(ticks[i]);
        l.push_back(labels[i]);
      }
    }
    a->SetYTicks(t, l);
    a->Legend(LegendOptions{.corner = Corner::kBest});
  }
  thread_local Renderer renderer;
  renderer.RenderToFile(f, png);
}

}  // namespace fasp::render
