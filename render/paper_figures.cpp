// The paper's figure set from our own runs (see paper_figures.h): Fig. 2 GP regression
// (posterior (16) on binned ABS data, prior (8)-(10)), Fig. 3 an AEB run, Fig. 4 an ACC run
// (posterior bounds (37)-(38), camera confidence (11)-(12)), and the Monte Carlo
// calibration / distribution plots of Table I. Draws scene data only: every curve and band
// was computed by scene/.
#include "render/paper_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/figure.h"
#include "render/renderer.h"
#include "render/scene_draw_internal.h"
#include "render/vehicle_shape.h"

namespace fasp::render {

namespace {

using internal::Draw;

constexpr double kKph = 3.6;  // m/s → km/h (figures are an edge: km/h on the axes)

FigureOptions PaperOptions() {
  FigureOptions o;
  o.supersample = 2;
  o.theme = Theme::Paper();
  return o;
}

void Save(Figure& f, const std::filesystem::path& png) {
  thread_local Renderer renderer;  // one OSMesa context per calling thread
  renderer.RenderToFile(f, png);
}

/// m/s → km/h, element by element.
std::vector<double> Kph(const std::vector<double>& v) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] * kKph;
  return out;
}

std::string Fmt(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace

// ---- Fig. 2 ---------------------------------------------------------------------------------

void DrawGpRegressionFigure(const scene::GpRegressionScene& sc, const std::filesystem::path& png) {
  Figure f(1600, 900, PaperOptions());
  Axes& a = f.AddAxes(PixelRect{8, 8, 1592, 892});
  Draw(a, sc.prior_bounds,
       FillStyle{.color = palette::kGrey.WithAlpha(0.30), .label = "prior bounds (±0.1)"});
  Draw(a, sc.posterior,
       FillStyle{.color = palette::kBlue.WithAlpha(0.25),
                 .label = Fmt("posterior %.0f %%", 100.0 * sc.posterior.level)});
  Draw(a, sc.prior_mean,
       LineStyle{.color = palette::kAxis,
                 .width_px = 1.5f,
                 .dash = Dash::kDashed,
                 .label = "prior mean (double sigmoid)"});
  Draw(
      a, sc.truth,
      LineStyle{.color = palette::kBlack, .width_px = 1.5f, .dash = Dash::kDotted, .label = "true friction"});
  Draw(a, sc.posterior_mean, LineStyle{.color = palette::kBlue, .label = "GP posterior mean (Matérn-3/2)"});
  a.ErrorBars(sc.bins.x, sc.bins.lower, sc.bins.upper, LineStyle{.color = palette::kRed, .width_px = 1.5f},
              5.0f);
  a.Scatter(
      sc.bins.x, sc.bins.y,
      MarkerStyle{.size_px = 9.0f, .color = palette::kRed, .label = "ABS estimate, 5 m bins (±2 s.e.)"});
  a.SetXLabel("position s [m]").SetYLabel("friction μ [−]");
  a.SetTitle("GP regression on ABS-braking friction data (synthetic: our plant, known profile)");
  a.SetXLimits(sc.x.min, sc.x.max);
  a.Legend();
  Save(f, png);
}

// ---- Fig. 3 ---------------------------------------------------------------------------------

void DrawAebRunFigure(const scene::AebRunScene& sc, const std::filesystem::path& png) {
  if (sc.speed.empty()) throw std::invalid_argument("DrawAebRunFigure: the scene has no speed trace");
  FigureOptions fo = PaperOptions();
  Figure f(1600, 1150, fo);
  auto ax = f.Subplots(3, 1, GridSpec{.hspace_px = 6.0f, .height_ratios = {1.5f, 1.0f, 1.0f}});
  for (Axes* a : ax) a->SetXLimits(sc.x.min, sc.x.max);
  // (a) velocity.
  Axes& va = *ax[0];
  if (!sc.safe_speed.empty()) {
    const std::vector<double> lo = Kph(sc.safe_speed.lower), hi = Kph(sc.safe_speed.upper);
    va.Band(sc.safe_speed.x, lo, hi,
            FillStyle{.color = palette::kGreen.WithAlpha(0.14),
                      .edge = palette::kGreen.WithAlpha(0.8),
                      .label = "safe speed envelope √(2g·m_lower·(s_stop − s))"});
  }
  bool first = true;
  for (const scene::Polyline& p : sc.predictions) {
    const std::vector<double> pv = Kph(p.y);
    va.Line(p.x, pv,
            LineStyle{.color = palette::kOrange,
                      .width_px = 1.6f,
                      .label = first ? "MPC predictions (every 10 m)" : ""});
    const double sx[] = {p.x.front()}, sv[] = {pv.front()};
    va.Scatter(sx, sv, MarkerStyle{.size_px = 5.0f, .color = palette::kOrange});
    first = false;
  }
  va.Line(sc.speed.x, Kph(sc.speed.y), LineStyle{.color = palette::kBlue, .label = "velocity"});
  va.VLine(
      sc.braking_start_m,
      LineStyle{.color = palette::kGrey, .width_px = 1.5f, .dash = Dash::kDotted, .label = "braking start"});
  va.VLine(sc.stop_m, LineStyle{.color = palette::kRed,
                                .width_px = 2.0f,
                                .dash = Dash::kDashed,
                                .label = "terminal target (stop point)"});
  va.SetYLabel("velocity v [km/h]").SetPanelLabel("(a)").ShowXTickLabels(false);
  std::string title = std::string(sc.hit ? "AEB run with a hit" : "AEB run without a hit") +
                      " at prescribed risk " + Fmt("%.0f %%", 100.0 * sc.risk);
  if (std::isfinite(sc.impact_speed_mps)) {
    title += Fmt(" — speed at the stop point %.1f km/h", sc.impact_speed_mps * kKph);
  }
  va.SetTitle(title);
  va.Legend(LegendOptions{.corner = Corner::kUpperRight});
  // (b) friction.
  Axes& fa = *ax[1];
  Draw(fa, sc.envelope,
       FillStyle{.color = palette::kGrey.WithAlpha(0.35), .label = "envelopes μ_envL … μ_envU"});
  Draw(fa, sc.truth, LineStyle{.color = palette::kBlack, .width_px = 1.75f, .label = "true friction"});
  if (!sc.bound.empty())
    Draw(fa, sc.bound,
         LineStyle{.color = palette::kRed, .dash = Dash::kDashDot, .label = "bound used m_lower"});
  fa.VLine(sc.stop_m, LineStyle{.color = palette::kRed, .width_px = 2.0f, .dash = Dash::kDashed});
  fa.SetYLabel("friction μ [−]").SetPanelLabel("(b)").ShowXTickLabels(false);
  fa.Legend(LegendOptions{.columns = 3});
  // (c) acceleration.
  Axes& aa = *ax[2];
  Draw(aa, sc.command, LineStyle{.color = palette::kPurple, .dash = Dash::kDashed, .label = "command"});
  Draw(aa, sc.accel, LineStyle{.color = palette::kBlue, .label = "actual"});
  aa.VLine(sc.stop_m, LineStyle{.color = palette::kRed, .width_px = 2.0f, .dash = Dash::kDashed});
  aa.SetYLabel("accel. a [m/s²]").SetXLabel("position s [m]").SetPanelLabel("(c)");
  aa.Legend(LegendOptions{.columns = 2});
  Save(f, png);
}

// ---- Fig. 4 ---------------------------------------------------------------------------------

void DrawAccRunFigure(const scene::AccRunScene& sc, const std::filesystem::path& png) {
  if (sc.snapshots.size() != 5) {
    throw std::invalid_argument("DrawAccRunFigure: the scene has " + std::to_string(sc.snapshots.size()) +
                                " snapshots; need 5");
  }
  const double x0 = sc.x.min, x1 = sc.x.max;
  const Color colors[] = {palette::kBlue, palette::kGreen, palette::kOrange, palette::kPurple,
                          palette::kDarkRed};

  Figure f(1600, 1250, PaperOptions());
  auto ax = f.Subplots(3, 1, GridSpec{.hspace_px = 6.0f, .height_ratios = {1.6f, 0.7f, 1.2f}});
  for (Axes* a : ax) a->SetXLimits(x0, x1);
  // (a) friction: true bounds (envelopes), true friction, posterior bounds (37)-(38) seen
  // from each snapshot over the camera range.
  Axes& fa = *ax[0];
  Draw(fa, sc.envelope,
       FillStyle{.color = palette::kGrey.WithAlpha(0.30), .label = "true friction bounds μ_envL … μ_envU"});
  for (int k = 0; k < 5; ++k) {
    Draw(fa, sc.snapshots[k].posterior_bounds,
         FillStyle{
             .color = colors[k].WithAlpha(0.08),
             .edge = colors[k],
             .edge_width_px = 1.5f,
             .label = k == 0 ? Fmt("GP posterior bounds (risk %.0f %%) from each position", 100.0 * sc.risk)
                             : ""});
  }
  Draw(fa, sc.truth, LineStyle{.color = palette::kBlack, .width_px = 1.75f, .label = "true friction"});
  fa.SetYLabel("friction μ [−]")
      .SetPanelLabel("(a)")
      .ShowXTickLabels(false)
      .Legend(LegendOptions{.columns = 1});
  // Camera confidence c_cam(s − ego) (11) for each snapshot.
  Axes& ca = *ax[1];
  for (int k = 0; k < 5; ++k) {
    Draw(ca, sc.snapshots[k].camera, LineStyle{.color = colors[k], .width_px = 2.0f});
    const double ex[] = {sc.snapshots[k].ego.s_m}, ey[] = {1.0};
    ca.Scatter(ex, ey, MarkerStyle{.shape = MarkerShape::kTriangle, .size_px = 9.0f, .color = colors[k]});
  }
  ca.SetYLimits(0.0, 1.1).SetYLabel("camera c_cam [−]").ShowXTickLabels(false);
  // (b) ego and lead at the same five positions: rows, vehicles to scale along s, speed
  // (up) and braking-force arrows (towards −s) scaled in pixels.
  Axes& va = *ax[2];
  va.SetYLimits(-0.5, 4.6).SetGrid(true, false);
  const VehicleShape ego_shape{.body = palette::kBlue, .label = "ego"};
  const VehicleShape lead_shape{.body = palette::kRed, .label = "lead"};
  for (int k = 0; k < 5; ++k) {
    const scene::AccSnapshot& p = sc.snapshots[k];
    const double y = 4.0 - k;
    VehicleShape e = ego_shape, l = lead_shape;
    if (k > 0) {
      e.label.clear();
      l.label.clear();
    }
    // Row height 1: the top view is drawn with a 0.5-unit width, length to scale in s.
    e.width_m = l.width_m = 0.45;
    DrawVehicleTop(va, p.ego.s_m, y, e);
    va.ArrowPx(p.ego.s_m, y + 0.32, static_cast<float>(p.ego.speed_mps * 2.5), 0.0f,
               ArrowStyle{.color = palette::kDarkBlue,
                          .width_px = 2.5f,
                          .label = k == 0 ? "velocity (2.5 px per m/s)" : ""});
    if (p.ego.accel_mps2 < 0.0) {
      va.ArrowPx(p.ego.s_m - ego_shape.length_m, y - 0.32, static_cast<float>(p.ego.accel_mps2 * 12.0), 0.0f,
                 ArrowStyle{.color = palette::kOrange,
                            .width_px = 2.5f,
                            .label = k == 0 ? "braking force (12 px per m/s²)" : ""});
    }
    if (p.lead) {
      // The lead's logged position is its rear bumper.
      DrawVehicleTop(va, p.lead->s_m + lead_shape.length_m, y, l);
      va.ArrowPx(p.lead->s_m + lead_shape.length_m, y + 0.32, static_cast<float>(p.lead->speed_mps * 2.5),
                 0.0f, ArrowStyle{.color = palette::kDarkRed, .width_px = 2.5f});
    }
    const double right = p.lead ? p.lead->s_m + lead_shape.length_m : p.ego.s_m;
    va.Text(right + 0.03 * (x1 - x0), y,
            Fmt("t = %.1f s", p.time_s) + Fmt(", v = %.0f km/h", p.ego.speed_mps * kKph) +
                (std::isfinite(p.gap_m) ? Fmt(", gap %.1f m", p.gap_m) : std::string()),
            TextStyle{.color = colors[k], .v_align = VAlign::kMiddle, .bold = true});
  }
  va.SetYTicks({}).ShowYTickLabels(false).SetXLabel("position s [m]").SetPanelLabel("(b)");
  va.Legend(LegendOptions{.corner = Corner::kUpperRight, .columns = 2});
  Save(f, png);
}

// ---- Monte Carlo ---------------------------------------------------------------------------

void DrawCalibrationFigure(const std::vector<CalibrationPoint>& points, const std::string& title,
                           const std::filesystem::path& png) {
  if (points.empty()) throw std::invalid_argument("DrawCalibrationFigure: no points");
  std::vector<double> r, h, lo, hi;
  double top = 0.0;
  for (const auto& p : points) {
    if (p.runs <= 0)
      throw std::invalid_argument("DrawCalibrationFigure: a point has runs = " + std::to_string(p.runs));
    r.push_back(p.risk);
    h.push_back(static_cast<double>(p.hits) / static_cast<double>(p.runs));
    lo.push_back(p.ci95_low);
    hi.push_back(p.ci95_high);
    top = std::max({top, p.risk, p.ci95_high});
  }
  top = std::min(1.0, top * 1.15);
  Figure f(1200, 1000, PaperOptions());
  Axes& a = f.AddAxes(PixelRect{8, 8, 1192, 992});
  const double id[] = {0.0, top};
  a.Line(id, id,
         LineStyle{.color = palette::kGrey,
                   .width_px = 2.0f,
                   .dash = Dash::kDashed,
                   .label = "identity (hit rate = risk)"});
  a.ErrorBars(r, lo, hi,
              LineStyle{.color = palette::kBlue, .width_px = 2.0f, .label = "95 % interval (Wilson)"}, 6.0f);
  a.Scatter(r, h, MarkerStyle{.size_px = 11.0f, .color = palette::kBlue, .label = "empirical hit rate"});
  for (std::size_t i = 0; i < points.size(); ++i) {
    // Beside the point (right of it, or left of it near the right edge) so that no label
    // is clipped by the axes box.
    const bool left_side = r[i] > 0.8 * top;
    a.Text(r[i] + (left_side ? -0.015 : 0.015) * top, h[i],
           std::to_string(points[i].hits) + "/" + std::to_string(points[i].runs),
           TextStyle{.color = palette::kText,
                     .h_align = left_side ? HAlign::kRight : HAlign::kLeft,
                     .v_align = VAlign::kMiddle});
  }
  a.SetXLimits(-0.02 * top, 1.04 * top).SetYLimits(-0.02 * top, 1.04 * top);
  a.SetXLabel("prescribed risk α_T [−]").SetYLabel("hit rate [−]").SetTitle(title);
  a.Legend(LegendOptions{.corner = Corner::kUpperLeft});
  Save(f, png);
}

namespace {
void Histogram(Axes& a, const std::vector<double>& data, Color color, const std::string& label) {
  if (data.empty()) {
    a.Text(0.5, 0.5, "no data", TextStyle{.h_align = HAlign::kCenter, .v_align = VAlign::kMiddle},
           Space::kAxes);
    return;
  }
  const auto [mn, mx] = std::minmax_element(data.begin(), data.end());
  double lo = *mn, hi = *mx;
  // Speeds are shown in km/h: a spread below 0.1 km/h (e.g. the pre-braking speed on a
  // spatially uniform road, identical up to plant round-off) is one bar, not a histogram of
  // round-off, so the axis covers at least 1 km/h around the data.
  if (hi - lo < 0.1) {
    const double mid = 0.5 * (lo + hi);
    lo = mid - 0.5;
    hi = mid + 0.5;
  }
  // Bin width: a 1-2-5 step giving about √n bins (5 to 25).
  const int bins =
      std::clamp(static_cast<int>(std::lround(std::sqrt(static_cast<double>(data.size())))), 5, 25);
  const double w = NiceStep(hi - lo, bins + 1);
  const double start = std::floor(lo / w) * w;
  const int n = std::max(1, static_cast<int>(std::ceil((hi - start) / w + 1e-9)));
  std::vector<double> edges(n + 1), counts(n, 0.0);
  for (int i = 0; i <= n; ++i) edges[i] = start + w * i;
  for (double d : data) counts[std::clamp(static_cast<int>((d - start) / w), 0, n - 1)] += 1.0;
  a.Bars(edges, counts,
         FillStyle{.color = color.WithAlpha(0.55), .edge = color, .edge_width_px = 1.25f, .label = label});
  a.SetMargins(0.02, 0.0);
  const double top = *std::max_element(counts.begin(), counts.end());
  a.SetYLimits(0.0, top * 1.12);
  // Counts are integers: integer tick steps.
  const double step = std::max(1.0, NiceStep(top, 6));
  std::vector<double> ticks;
  for (double t = 0.0; t <= top * 1.12 + 1e-9; t += step) ticks.push_back(t);
  a.SetYTicks(ticks);
}
}  // namespace

void DrawDistributionsFigure(const std::vector<double>& pre_braking_speed_kph,
                             const std::vector<double>& impact_speed_kph, const std::string& title,
                             const std::filesystem::path& png) {
  Figure f(1600, 700, PaperOptions());
  f.SetTitle(title);
  auto ax = f.Subplots(1, 2);
  Histogram(*ax[0], pre_braking_speed_kph, palette::kBlue,
            Fmt("%.0f runs", static_cast<double>(pre_braking_speed_kph.size())));
  ax[0]->SetXLabel("pre-braking speed [km/h]").SetYLabel("runs [−]").SetPanelLabel("(a)").Legend();
  Histogram(*ax[1], impact_speed_kph, palette::kRed,
            Fmt("%.0f hits", static_cast<double>(impact_speed_kph.size())));
  ax[1]->SetXLabel("impact speed [km/h]").SetYLabel("runs [−]").SetPanelLabel("(b)").Legend();
  Save(f, png);
}

}  // namespace fasp::render
