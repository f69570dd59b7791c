// `fasp paper` sensitivity stage (see paper_sensitivity.h).
#include "app/paper_sensitivity.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/sensitivity_figure.h"
#include "dist/mpi_context.h"
#include "results/atomic_file.h"
#include "sim/monte_carlo.h"
#include "sim/scenario.h"

namespace fasp::app {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

using Modifier = std::function<void(sim::Scenario&)>;

/// One curve: a row of Table II / IV as a modifier of the base scenario.
struct Series {
  std::string label;
  Modifier row;
  /// Independent of the parameter: run once and drawn flat (a reference).
  bool reference = false;
};

struct Parameter {
  std::string id;     // file stem
  std::string name;   // "snow → ice position"
  std::string unit;   // "m"
  std::string key;    // where it lives
  std::string why;    // why the value used was chosen
  double chosen;
  std::vector<double> values;
  std::function<void(sim::Scenario&, double)> apply;
  std::vector<Series> series;
};

void Upper(sim::Scenario& s) { s.controller.lead_friction = controller::LeadFriction::kUpper; }
void Mean(sim::Scenario& s) { s.controller.lead_friction = controller::LeadFriction::kMean; }

std::vector<Parameter> Parameters() {
  const Series upper{"lead upper (Table II row 1)", Upper};
  const Series mean{"lead mean (Table II row 2)", Mean};
  std::vector<Parameter> p;
  p.push_back({"step_position", "snow → ice position", "m", "friction.transitions[0].at_m",
               "centred at the lead's braking point (175 m), so the lead brakes on ice and the ego crosses the "
               "step while braking",
               175.0, {150.0, 175.0, 200.0, 230.0},
               [](sim::Scenario& s, double v) { s.friction.envelope.steps.at(0).at_m = v; }, {upper, mean}});
  p.push_back({"view_distance", "S_view (camera range)", "m", "camera.view_distance_m",
               "a typical camera range; only matters when c_view < 1", 100.0, {50.0, 100.0, 150.0, 200.0},
               [](sim::Scenario& s, double v) { s.friction.camera.view_distance_m = v; },
               {{"camera 60 % · lead upper (Table II row 5)",
                 [](sim::Scenario& s) {
                   Upper(s);
                   s.friction.camera.confidence_at_view = 0.6;
                 }},
                {"camera 100 % · lead upper (no S_view dependence)", Upper, true}}});
  p.push_back({"lag", "τ_av (actuator lag of the model, buffer V τ_av)", "s", "controller.lag_s",
               "the plant's brake-actuator time constant", 0.15, {0.05, 0.15, 0.3},
               [](sim::Scenario& s, double v) { s.controller.lag_s = v; },
               {upper,
                {"with buffer V τ_av, occluded (Table IV CC-MPC)", [](sim::Scenario& s) {
                   Upper(s);
                   s.controller.actuator_buffer = true;
                   s.controller.occlusion = true;
                 }}}});
  p.push_back({"standstill_gap", "Δd_min (standstill gap, also the hit threshold)", "m",
               "acc.standstill_gap_m", "a common standstill gap", 2.0, {1.0, 2.0, 4.0},
               [](sim::Scenario& s, double v) { s.controller.standstill_gap_m = v; }, {upper, mean}});
  p.push_back({"control_rate", "control rate", "Hz", "controller.control_rate_hz",
               "a usual ACC update rate", 20.0, {10.0, 20.0, 50.0},
               [](sim::Scenario& s, double v) { s.sim.control_rate_hz = v; }, {upper, mean}});
  p.push_back({"full_braking", "full braking below S*_eff", "m", "controller.full_braking_below_m",
               "the paper's 10 m (§VII-D-2); with S = 10 m the in-horizon stop can then never run", 10.0,
               {2.0, 5.0, 10.0}, [](sim::Scenario& s, double v) { s.controller.full_braking_below_m = v; },
               {upper, mean}});
  return p;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string Pct(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * v);
  return buf;
}

struct Point {
  double value = 0.0;
  long runs = 0, hits = 0;
  double hit_rate = 0.0, lo = 0.0, hi = 0.0;
};

/// The message a reader needs: range per series, and whether the series keep their order.
std::string Message(const Parameter& p, const std::vector<std::vector<Point>>& pts) {
  std::string m;
  for (std::size_t k = 0; k < p.series.size(); ++k) {
    const auto& v = pts[k];
    auto [mn, mx] = std::minmax_element(v.begin(), v.end(),
                                        [](const Point& a, const Point& b) { return a.hit_rate < b.hit_rate; });
    if (!m.empty()) m += "; ";
    if (p.series[k].reference) {
      m += p.series[k].label + ": " + Pct(v.front().hit_rate);
      continue;
    }
    m += p.series[k].label + ": " + Pct(mn->hit_rate) + " (" + Num(mn->value) + " " + p.unit + ") to " +
         Pct(mx->hit_rate) + " (" + Num(mx->value) + " " + p.unit + ")";
  }
  if (p.series.size() >= 2) {
    // Does the first series stay on the same side of the second at every value?
    int above = 0, below = 0, overlap = 0;
    for (std::size_t i = 0; i < pts[0].size(); ++i) {
      const Point& a = pts[0][i];
      const Point& b = pts[1][i];
      if (a.lo > b.hi) ++above;
      else if (a.hi < b.lo) ++below;
      else ++overlap;
    }
    const int n = static_cast<int>(pts[0].size());
    m += ". Ordering of \"" + p.series[0].label + "\" vs \"" + p.series[1].label + "\": ";
    if (below == n) m += "below at every value (95 % intervals apart): the ordering survives";
    else if (above == n) m += "above at every value (95 % intervals apart): the ordering survives";
    else m += std::to_string(below) + " below, " + std::to_string(above) + " above, " + std::to_string(overlap) +
              " overlapping of " + std::to_string(n) + " values — not resolved at this run count";
  }
  return m + ".";
}

}  // namespace

int SensitivityRunsPerPoint(int runs) { return std::max(10, runs / 25); }

bool RunSensitivity(const PaperOptions& o) {
  const fs::path dir = o.out_dir / "sensitivity";
  if (dist::IsRoot()) fs::create_directories(dir);  // under MPI rank 0 writes
  sim::ScenarioSet set = sim::LoadScenarioFile(o.assets_dir / "scenarios" / "table2_acc_factors.toml");
  sim::Scenario base = set.base;  // camera 100 % · not occluded · lead upper
  if (!o.solver.empty()) base.solver = o.solver;
  const int runs = SensitivityRunsPerPoint(o.runs);
  Json out;
  out["about"] = "Sensitivity of the ACC hit rate (Table II scenario) to parameters the paper does not give; "
                 "each point is a Monte Carlo batch with few runs (seed as the tables), 95 % Wilson intervals.";
  out["base_scenario"] = "table2_acc_factors.toml";
  out["runs_per_point"] = runs;
  out["seed"] = o.seed;
  out["risk"] = base.controller.risk;
  Json params = Json::array();
  for (const Parameter& p : Parameters()) {
    std::vector<std::vector<Point>> pts(p.series.size());
    Json jp;
    jp["id"] = p.id;
    jp["name"] = p.name;
    jp["unit"] = p.unit;
    jp["key"] = p.key;
    jp["chosen"] = p.chosen;
    jp["why"] = p.why;
    Json js = Json::array();
    for (std::size_t k = 0; k < p.series.size(); ++k) {
      const Series& ser = p.series[k];
      Json points = Json::array();
      Point ref{};
      for (std::size_t i = 0; i < p.values.size(); ++i) {
        Point pt;
        pt.value = p.values[i];
        if (ser.reference && i > 0) {
          pt = ref;
          pt.value = p.values[i];
        } else {
          sim::Scenario s = base;
          ser.row(s);
          p.apply(s, ser.reference ? p.chosen : p.values[i]);
          s.label = p.name + " = " + Num(pt.value) + " · " + ser.label;
          sim::McOptions mc;
          mc.runs = runs;
          mc.seed = o.seed;
          mc.jobs = o.jobs;
          mc.reuse = o.reuse;
          mc.progress_label = "sensitivity " + p.id + " " + Num(pt.value);
          const sim::McResult r = sim::RunMonteCarlo(s, mc, {});
          if (r.interrupted) return false;
          pt.runs = r.summary.runs;
          pt.hits = r.summary.hits;
          pt.hit_rate = r.summary.hit_rate;
          pt.lo = r.summary.hit_rate_ci95.lo;
          pt.hi = r.summary.hit_rate_ci95.hi;
          ref = pt;
        }
        pts[k].push_back(pt);
        points.push_back({{"value", pt.value}, {"runs", pt.runs}, {"hits", pt.hits}, {"hit_rate", pt.hit_rate},
                          {"hit_rate_ci95", {pt.lo, pt.hi}}});
      }
      js.push_back({{"label", ser.label}, {"reference", ser.reference}, {"points", points}});
    }
    jp["series"] = js;
    jp["message"] = Message(p, pts);
    render::SensitivityPlot plot;
    plot.title = "Hit rate vs " + p.name + " (" + std::to_string(runs) + " runs per point)";
    plot.x_label = p.name + " [" + p.unit + "]";
    plot.chosen = p.chosen;
    plot.risk = base.controller.risk;
    for (std::size_t k = 0; k < p.series.size(); ++k) {
      render::SensitivitySeries s;
      s.label = p.series[k].label;
      for (const Point& pt : pts[k]) {
        s.value.push_back(pt.value);
        s.hit_rate.push_back(pt.hit_rate);
        s.ci95_low.push_back(pt.lo);
        s.ci95_high.push_back(pt.hi);
      }
      plot.series.push_back(std::move(s));
    }
    const std::string png = "sensitivity_" + p.id + ".png";
    if (dist::IsRoot()) render::DrawSensitivityFigure(plot, dir / png);  // under MPI rank 0 draws
    jp["figure"] = png;
    params.push_back(jp);
  }
  out["parameters"] = params;
  if (dist::IsRoot()) results::WriteFileAtomic(dir / "sensitivity.json", out.dump(2) + "\n");
  return true;
}

}  // namespace fasp::app
