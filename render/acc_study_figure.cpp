// ACC lead-model figure: three panels side by side, the risk on a log axis in each; one colour
// per road, one marker and line style per lead model.
#include "render/acc_study_figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "render/figure.h"
#include "render/renderer.h"

namespace fasp::render {
namespace {

constexpr double kFloor = 5e-4;  // hit rates of 0 are drawn at 0.05 % (open markers)

double L(double p) {
  return std::log10(std::max(p, kFloor));
}

std::string Percent(double p) {
  char buf[32];
  std::snprintf(buf, sizeof buf, p < 0.01 ? "%.1f %%" : "%.0f %%", 100.0 * p);
  return buf;
}

const Color kRoadColors[] = {palette::kBlue,    palette::kRed,  palette::kGreen,  palette::kPurple,
                             palette::kOrange,  palette::kCyan, palette::kYellow, palette::kDarkBlue,
                             palette::kDarkRed, palette::kGrey};

void RiskTicks(Axes& a, double x0, double x1) {
  std::vector<double> xt;
  std::vector<std::string> xl;
  for (double p : {0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0}) {
    if (L(p) >= x0 && L(p) <= x1) {
      xt.push_back(L(p));
      xl.push_back(Percent(p));
    }
  }
  a.SetXTicks(xt, xl);
}

}  // namespace

void DrawAccStudyFigure(const std::vector<AccStudyPoint>& points, const std::string& title,
                        const std::filesystem::path& png) {
  if (points.empty()) throw std::invalid_argument("DrawAccStudyFigure: no points");
  std::map<std::string, int> road_index, model_index;
  double risk_min = 1.0, risk_max = 0.0;
  long runs_max = 1;
  for (const auto& p : points) {
    road_index.emplace(p.road, 0);
    risk_min = std::min(risk_min, p.risk);
    risk_max = std::max(risk_max, p.risk);
    runs_max = std::max(runs_max, p.runs);
  }
  int k = 0;
  for (auto& [road, index] : road_index) index = k++;
  // Models in the order they first appear (the first one, the reference, dashed with squares).
  for (const auto& p : points) {
    if (model_index[p.model] == 0 && p.model != points.front().model) model_index[p.model] = ++k;
  }
  const int roads = static_cast<int>(road_index.size());
  const double x0 = L(risk_min) - 0.3, x1 = L(risk_max) + 0.3;
  auto jitter = [&](const AccStudyPoint& p) {
    const double road = roads > 1 ? road_index[p.road] / static_cast<double>(roads - 1) - 0.5 : 0.0;
    return 0.12 * road + (model_index[p.model] == 0 ? -0.03 : 0.03);
  };
  auto model_marker = [&](const std::string& model) {
    return model_index[model] == 0 ? MarkerShape::kSquare : MarkerShape::kCircle;
  };
  auto model_dash = [&](const std::string& model) {
    return model_index[model] == 0 ? Dash::kDashed : Dash::kSolid;
  };

  FigureOptions fo;
  fo.supersample = 2;
  fo.theme = Theme::Paper();
  Figure f(2100, 800, fo);
  Axes& hit = f.AddAxes(PixelRect{8, 8, 760, 792});
  Axes& gap = f.AddAxes(PixelRect{770, 8, 1430, 792});
  Axes& tgap = f.AddAxes(PixelRect{1440, 8, 2092, 792});

  // (a) Hit rate against risk.
  const double y0 = L(kFloor) - 0.1, y1 = 0.0;
  {
    const double xs[] = {x0, x1};
    hit.Line(xs, xs,
             LineStyle{.color = palette::kGrey,
                       .width_px = 2.0f,
                       .dash = Dash::kDashed,
                       .label = "identity (hit rate = risk)"});
    std::vector<double> xs2, ys;
    for (int i = 0; i <= 60; ++i) {
      const double lx = x0 + (x1 - x0) * i / 60.0;
      const double p = std::pow(10.0, lx);
      xs2.push_back(lx);
      ys.push_back(L(std::min(1.0, p + 3.0 * std::sqrt(p * (1.0 - p) / runs_max))));
    }
    hit.Line(xs2, ys,
             LineStyle{.color = palette::kOrange,
                       .width_px = 2.0f,
                       .dash = Dash::kDotted,
                       .label = "tolerance α + 3σ_MC (N = " + std::to_string(runs_max) + ")"});
    std::vector<double> xs3, ys3;
    for (int i = 0; i <= 60; ++i) {
      const double lx = x0 + (x1 - x0) * i / 60.0;
      xs3.push_back(lx);
      ys3.push_back(L(0.3 * std::pow(10.0, lx)));
    }
    hit.Line(xs3, ys3,
             LineStyle{.color = palette::kGrey, .width_px = 1.5f, .dash = Dash::kDotted, .label = "0.3 α"});
  }
  for (const auto& [model, mi] : model_index) {
    for (const auto& [road, ri] : road_index) {
      std::vector<double> x, y, lo, hi, xz, yz;
      for (const auto& p : points) {
        if (p.model != model || p.road != road) continue;
        const double lx = L(p.risk) + jitter(p);
        x.push_back(lx);
        lo.push_back(L(p.ci95_low));
        hi.push_back(L(p.ci95_high));
        if (p.hits == 0) {
          xz.push_back(lx);
          yz.push_back(L(p.hit_rate));
        } else {
          y.push_back(L(p.hit_rate));
        }
      }
      const Color c = kRoadColors[ri % 10];
      hit.ErrorBars(x, lo, hi, LineStyle{.color = c.WithAlpha(0.5), .width_px = 1.5f}, 4.0f);
      std::vector<double> xh;
      for (std::size_t i = 0, j = 0; i < x.size(); ++i) {
        if (j < xz.size() && x[i] == xz[j]) {
          ++j;
        } else {
          xh.push_back(x[i]);
        }
      }
      hit.Scatter(xh, y,
                  MarkerStyle{.shape = model_marker(model),
                              .size_px = 10.0f,
                              .color = c,
                              .filled = true,
                              .label = ri == 0 ? model : ""});
      if (!xz.empty())
        hit.Scatter(xz, yz,
                    MarkerStyle{.shape = model_marker(model), .size_px = 10.0f, .color = c, .filled = false});
    }
  }
  std::vector<double> yt;
  std::vector<std::string> yl;
  for (double p : {0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0}) {
    if (L(p) >= y0 - 1e-9 && L(p) <= y1 + 1e-9) {
      yt.push_back(L(p));
      yl.push_back(Percent(p));
    }
  }
  hit.SetXLimits(x0, x1).SetYLimits(y0, y1).SetYTicks(yt, yl);
  RiskTicks(hit, x0, x1);
  hit.SetXLabel("prescribed risk α_T (colour: road)").SetYLabel("hit rate (open: 0 hits, drawn at 0.05 %)");
  hit.SetTitle("(a) " + title);
  hit.Legend(LegendOptions{.corner = Corner::kUpperLeft});

  // (b), (c) Following: mean gap and time gap when the lead brakes.
  auto following = [&](Axes& a, double AccStudyPoint::*field, const std::string& ylabel,
                       const std::string& t) {
    double lo = 1e300, hi = -1e300;
    for (const auto& [model, mi] : model_index) {
      for (const auto& [road, ri] : road_index) {
        std::vector<double> x, y;
        for (const auto& p : points) {
          if (p.model != model || p.road != road || !std::isfinite(p.*field)) continue;
          x.push_back(L(p.risk));
          y.push_back(p.*field);
          lo = std::min(lo, p.*field);
          hi = std::max(hi, p.*field);
        }
        if (x.empty()) continue;
        const Color c = kRoadColors[ri % 10];
        a.Line(
            x, y,
            LineStyle{.color = c, .width_px = 2.0f, .dash = model_dash(model), .label = mi == 0 ? road : ""});
        a.Scatter(x, y,
                  MarkerStyle{.shape = model_marker(model), .size_px = 8.0f, .color = c, .filled = true});
      }
    }
    if (!(hi >= lo)) lo = 0.0, hi = 1.0;
    // Headroom above the data for the legend of the roads.
    a.SetXLimits(x0, x1).SetYLimits(0.0, hi * (1.0 + 0.12 * (roads + 1) / 2.0) + 1e-9);
    RiskTicks(a, x0, x1);
    a.SetXLabel("prescribed risk α_T (dashed, squares: " + points.front().model + ")").SetYLabel(ylabel);
    a.SetTitle(t);
    a.Legend(LegendOptions{.corner = Corner::kUpperCenter, .columns = 2});
  };
  following(gap, &AccStudyPoint::pre_braking_gap_m, "mean gap when the lead brakes [m]",
            "(b) pre-braking relative distance");
  following(tgap, &AccStudyPoint::cruise_time_gap_s, "mean time gap gap / V_ego [s]", "(c) cruise time gap");
  thread_local Renderer renderer;
  renderer.RenderToFile(f, png);
}

}  // namespace fasp::render
