// Calibration-suite figure: log–log axes so that 1 % and 30 % are equally legible.
#include "render/calibration_suite_figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "render/figure.h"
#include "render/renderer.h"

namespace fasp::render {
namespace {

constexpr double kRateFloor = 5e-4;  // hit rates of 0 are drawn at 0.05 % (open markers)

double LogRate(double p) {
  return std::log10(std::max(p, kRateFloor));
}

std::string PercentLabel(double p) {
  char buf[32];
  std::snprintf(buf, sizeof buf, p < 0.01 ? "%.1f %%" : "%.0f %%", 100.0 * p);
  return buf;
}

}  // namespace

void DrawCalibrationSuiteFigure(const std::vector<scene::CalibrationSuitePoint>& rows,
                                const std::string& title, const std::filesystem::path& png) {
  if (rows.empty()) throw std::invalid_argument("DrawCalibrationSuiteFigure: no rows");
  std::map<std::string, int> road_index;
  double risk_min = 1.0, risk_max = 0.0;
  long runs_max = 1;
  for (const auto& r : rows) {
    road_index.emplace(r.road, 0);
    risk_min = std::min(risk_min, r.risk);
    risk_max = std::max(risk_max, r.risk);
    runs_max = std::max(runs_max, r.runs);
  }
  int k = 0;
  for (auto& [road, index] : road_index) index = k++;
  const int roads = static_cast<int>(road_index.size());

  FigureOptions fo;
  fo.supersample = 2;
  fo.theme = Theme::Paper();
  Figure f(1400, 1000, fo);
  Axes& a = f.AddAxes(PixelRect{8, 8, 1392, 992});
  const double x0 = LogRate(risk_min) - 0.35, x1 = LogRate(risk_max) + 0.35;
  const double y0 = LogRate(kRateFloor) - 0.1, y1 = 0.0;
  {
    const double xs[] = {x0, x1};
    const double ys[] = {x0, x1};
    a.Line(xs, ys,
           LineStyle{.color = palette::kGrey,
                     .width_px = 2.0f,
                     .dash = Dash::kDashed,
                     .label = "identity (hit rate = risk)"});
  }
  {
    std::vector<double> xs, ys;
    for (int i = 0; i <= 60; ++i) {
      const double lx = x0 + (x1 - x0) * i / 60.0;
      const double p = std::pow(10.0, lx);
      xs.push_back(lx);
      ys.push_back(LogRate(std::min(1.0, p + 3.0 * std::sqrt(p * (1.0 - p) / runs_max))));
    }
    a.Line(xs, ys,
           LineStyle{.color = palette::kOrange,
                     .width_px = 2.0f,
                     .dash = Dash::kDotted,
                     .label = "tolerance α + 3σ_MC (N = " + std::to_string(runs_max) + ")"});
  }
  // One series per (verdict, mode, zero-hit) so the legend explains the markers.
  struct Series {
    std::vector<double> x, y, lo, hi;
  };
  std::map<int, Series> series;  // key = holds*4 + acc*2 + zero
  for (const auto& r : rows) {
    const double jitter =
        roads > 1 ? 0.16 * (road_index[r.road] / static_cast<double>(roads - 1) - 0.5) : 0.0;
    const int key = (r.holds ? 4 : 0) + (r.acc ? 2 : 0) + (r.hits == 0 ? 1 : 0);
    Series& s = series[key];
    s.x.push_back(LogRate(r.risk) + jitter);
    s.y.push_back(LogRate(r.hit_rate));
    s.lo.push_back(LogRate(r.ci95_low));
    s.hi.push_back(LogRate(r.ci95_high));
  }
  for (const auto& [key, s] : series) {
    const bool holds = key & 4, acc = key & 2, zero = key & 1;
    const Color c = holds ? palette::kBlue : palette::kRed;
    a.ErrorBars(s.x, s.lo, s.hi, LineStyle{.color = c.WithAlpha(0.6), .width_px = 1.5f}, 4.0f);
    std::string label = std::string(acc ? "ACC" : "AEB") + (holds ? ", holds" : ", above risk + 3σ") +
                        (zero ? " (0 hits, drawn at 0.05 %)" : "");
    a.Scatter(s.x, s.y,
              MarkerStyle{.shape = acc ? MarkerShape::kSquare : MarkerShape::kCircle,
                          .size_px = 10.0f,
                          .color = c,
                          .filled = !zero,
                          .label = label});
  }
  for (const auto& r : rows) {
    if (r.holds) continue;
    const double jitter =
        roads > 1 ? 0.16 * (road_index[r.road] / static_cast<double>(roads - 1) - 0.5) : 0.0;
    a.Text(LogRate(r.risk) + jitter + 0.02, LogRate(r.hit_rate), r.road.substr(0, 6),
           TextStyle{.color = palette::kDarkRed, .h_align = HAlign::kLeft, .v_align = VAlign::kMiddle});
  }
  std::vector<double> ticks;
  std::vector<std::string> labels;
  for (double p : {0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0}) {
    if (LogRate(p) >= y0 - 1e-9 && LogRate(p) <= y1 + 1e-9) {
      ticks.push_back(LogRate(p));
      labels.push_back(PercentLabel(p));
    }
  }
  std::vector<double> xt;
  std::vector<std::string> xl;
  for (double p : {0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0}) {
    if (LogRate(p) >= x0 && LogRate(p) <= x1) {
      xt.push_back(LogRate(p));
      xl.push_back(PercentLabel(p));
    }
  }
  a.SetXLimits(x0, x1).SetYLimits(y0, y1);
  a.SetXTicks(xt, xl).SetYTicks(ticks, labels);
  a.SetXLabel("prescribed risk α_T (log scale; roads spread sideways)").SetYLabel("hit rate (log scale)");
  a.SetTitle(title);
  a.Legend(LegendOptions{.corner = Corner::kUpperLeft});
  thread_local Renderer renderer;
  renderer.RenderToFile(f, png);
}

}  // namespace fasp::render
