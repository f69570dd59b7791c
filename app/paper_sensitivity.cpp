// `fasp paper` sensitivity stage (see paper_sensitivity.h).
#include "app/paper_sensitivity.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "controller/mpc_problem.h"
#include "dist/mpi_context.h"
#include "render/sensitivity_figure.h"
#include "results/atomic_file.h"
#include "results/paired_difference.h"
#include "sim/batch/monte_carlo.h"
#include "sim/scenario/scenario.h"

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
  std::string id;    // file stem
  std::string name;  // "snow → ice position"
  std::string unit;  // "m"
  std::string key;   // where it lives
  std::string why;   // why the value used was chosen
  double chosen;
  std::vector<double> values;
  std::function<void(sim::Scenario&, double)> apply;
  std::vector<Series> series;
  /// Runs per point as a multiple of SensitivityRunsPerPoint: enough for the panel's
  /// ordering question, whose paired difference is large for lead upper vs mean and a few
  /// points for camera 60 % vs 100 % and for buffer vs none (docs/sensitivity.md).
  int runs_factor = 1;
};

void Upper(sim::Scenario& s) {
  s.controller.lead_friction = controller::LeadFriction::kUpper;
}
void Mean(sim::Scenario& s) {
  s.controller.lead_friction = controller::LeadFriction::kMean;
}

/// `table4_mpc`: Table IV's CC-MPC row, whose RSS reading (unused by the MPC) the buffer
/// series takes so that its point at the chosen τ_av is that very batch.
std::vector<Parameter> Parameters(const sim::Scenario& table4_mpc) {
  const Series upper{"lead upper (Table II row 1)", Upper};
  const Series mean{"lead mean (Table II row 2)", Mean};
  std::vector<Parameter> p;
  p.push_back(
      {"step_position",
       "snow → ice position",
       "m",
       "friction.transitions[0].at_m",
       "centred at the lead's braking point (175 m), so the lead brakes on ice and the ego crosses the "
       "step while braking",
       175.0,
       {150.0, 175.0, 200.0, 230.0},
       [](sim::Scenario& s, double v) { s.friction.envelope.steps.at(0).at_m = v; },
       {upper, mean}});
  p.push_back({"view_distance",
               "S_view (camera range)",
               "m",
               "camera.view_distance_m",
               "a typical camera range; only matters when c_view < 1",
               100.0,
               {50.0, 100.0, 150.0, 200.0},
               [](sim::Scenario& s, double v) { s.friction.camera.view_distance_m = v; },
               {{"camera 60 % · lead upper (Table II row 5)",
                 [](sim::Scenario& s) {
                   Upper(s);
                   s.friction.camera.confidence_at_view = 0.6;
                 }},
                {"camera 100 % · lead upper (no S_view dependence)", Upper, true}},
               2});
  // The smallest τ_av is about the least the model's RK4 steps integrate stably at V_f
  // (the scenario reader refuses less; checked in RunSensitivity).
  p.push_back({"lag",
               "τ_av (actuator lag of the model, buffer V τ_av)",
               "s",
               "controller.lag_s",
               "the plant's brake-actuator time constant",
               0.15,
               {0.13, 0.15, 0.3},
               [](sim::Scenario& s, double v) { s.controller.lag_s = v; },
               {upper,
                {"with buffer V τ_av, occluded (Table IV CC-MPC)",
                 [rss = table4_mpc.rss](sim::Scenario& s) {
                   Upper(s);
                   s.controller.actuator_buffer = true;
                   s.controller.occlusion = true;
                   s.rss = rss;
                 }}},
               3});
  p.push_back({"standstill_gap",
               "Δd_min (standstill gap, also the hit threshold)",
               "m",
               "acc.standstill_gap_m",
               "a common standstill gap",
               2.0,
               {1.0, 2.0, 4.0},
               [](sim::Scenario& s, double v) { s.controller.standstill_gap_m = v; },
               {upper, mean}});
  p.push_back({"control_rate",
               "control rate",
               "Hz",
               "controller.control_rate_hz",
               "a usual ACC update rate",
               20.0,
               {10.0, 20.0, 50.0},
               [](sim::Scenario& s, double v) { s.sim.control_rate_hz = v; },
               {upper, mean}});
  p.push_back({"full_braking",
               "full braking below S*_eff",
               "m",
               "controller.full_braking_below_m",
               "the paper's 10 m (§VII-D-2); with S = 10 m the in-horizon stop can then never run",
               10.0,
               {2.0, 5.0, 10.0},
               [](sim::Scenario& s, double v) { s.controller.full_braking_below_m = v; },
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

/// "+12.5 pp [+0.8, +25.4]": a difference of hit rates with its interval, in points.
std::string PpInterval(const results::Difference& d) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%+.1f pp [%+.1f, %+.1f]", 100.0 * d.estimate, 100.0 * d.ci.lo,
                100.0 * d.ci.hi);
  return buf;
}

bool Resolved(const results::Difference& d) {
  return d.ci.lo > 0.0 || d.ci.hi < 0.0;
}

struct Point {
  double value = 0.0;
  long runs = 0, hits = 0;
  double hit_rate = 0.0, lo = 0.0, hi = 0.0;
  std::vector<results::RunRecord> rows;
  // Against the series' own point at the chosen value (not for that point or a reference).
  std::optional<results::PairedRuns> paired;
  std::optional<results::Difference> vs_chosen, impact_kph_vs_chosen;
};

/// One value of the ordering question: the first series against the second, same runs.
struct OrderingPoint {
  double value = 0.0;
  results::PairedCounts counts;
  results::Difference difference;
};

Json CountsJson(const results::PairedCounts& k, const char* first, const char* second) {
  return {{"pairs", k.n()},
          {"both", k.both},
          {first, k.first_only},
          {second, k.second_only},
          {"neither", k.neither}};
}

Json DifferenceJson(const results::Difference& d) {
  return {{"difference", d.estimate}, {"ci95", {d.ci.lo, d.ci.hi}}};
}

std::string OrderingVerdict(const Parameter& p, const std::vector<OrderingPoint>& ord, int runs) {
  std::vector<std::string> below, above, open;
  for (const OrderingPoint& o : ord) {
    const std::string v = Num(o.value) + " " + p.unit;
    if (o.difference.ci.hi < 0.0)
      below.push_back(v);
    else if (o.difference.ci.lo > 0.0)
      above.push_back(v);
    else
      open.push_back(v);
  }
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
    return s;
  };
  const std::size_t n = ord.size();
  std::string m = "Ordering of \"" + p.series[0].label + "\" vs \"" + p.series[1].label +
                  "\" (paired over the same runs, 95 % score intervals of the difference): ";
  if (below.size() == n) return m + "below at every value: the ordering survives";
  if (above.size() == n) return m + "above at every value: the ordering survives";
  if (!below.empty() && !above.empty()) {
    return m + "it reverses — below at " + list(below) + ", above at " + list(above) +
           (open.empty() ? "" : ", not resolved at " + list(open));
  }
  const bool is_below = !below.empty();
  const std::vector<std::string>& resolved = is_below ? below : above;
  if (resolved.empty())
    return m + "not resolved at any value with " + std::to_string(runs) + " runs per point";
  return m + (is_below ? "below" : "above") + " at " + list(resolved) + "; not resolved at " + list(open) +
         " with " + std::to_string(runs) + " runs per point";
}

/// The message a reader needs: per series the hit rate at the chosen value and the paired
/// differences from it; then the ordering of the first two series.
std::string Message(const Parameter& p, const std::vector<std::vector<Point>>& pts, std::size_t chosen,
                    const std::vector<OrderingPoint>& ord, int runs) {
  std::string m;
  for (std::size_t k = 0; k < p.series.size(); ++k) {
    const auto& v = pts[k];
    if (!m.empty()) m += "; ";
    if (p.series[k].reference) {
      m += p.series[k].label + ": " + Pct(v.front().hit_rate) + " (run once)";
      continue;
    }
    m += p.series[k].label + ": " + Pct(v[chosen].hit_rate) + " at " + Num(p.chosen) + " " + p.unit +
         " (the tables' value); paired difference from it at";
    std::vector<std::string> differs;
    bool first = true;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i == chosen || !v[i].vs_chosen) continue;
      m += std::string(first ? " " : ", ") + Num(v[i].value) + " " + p.unit + " " +
           PpInterval(*v[i].vs_chosen);
      first = false;
      if (Resolved(*v[i].vs_chosen)) differs.push_back(Num(v[i].value) + " " + p.unit);
    }
    if (differs.empty()) {
      m += " — no difference resolved";
    } else {
      m += " — differs at ";
      for (std::size_t i = 0; i < differs.size(); ++i) m += (i ? ", " : "") + differs[i];
    }
  }
  if (p.series.size() >= 2) m += ". " + OrderingVerdict(p, ord, runs);
  return m + ".";
}

/// Rejects values the scenario reader would refuse for τ_av (a lag the RK4 steps of the
/// MPC's model or of the lead cannot integrate stably; sim/scenario/scenario_schema.cpp).
void CheckLagValues(const Parameter& p, const sim::Scenario& base) {
  const controller::SupervisorOptions& c = base.controller;
  const double least = std::max(controller::MinStableLagS(c.horizon_m / c.intervals, c.target_speed_mps),
                                controller::MinStableLagS(base.sim.plant_step_s));
  for (double v : p.values) {
    if (v < least) {
      throw std::logic_error("sensitivity " + p.id + ": τ_av = " + Num(v) + " s is below the stable lag " +
                             Num(least) + " s of the scenario");
    }
  }
}

}  // namespace

int SensitivityRunsPerPoint(int runs) {
  return std::max(10, runs / 25);
}

bool RunSensitivity(const PaperOptions& o) {
  const fs::path dir = o.out_dir / "sensitivity";
  const bool root = dist::IsRoot();
  if (root) fs::create_directories(dir);  // under MPI rank 0 writes
  sim::ScenarioSet set = sim::LoadScenarioFile(o.assets_dir / "scenarios" / "table2_acc_factors.toml");
  sim::Scenario base = set.base;  // camera 100 % · not occluded · lead upper
  if (!o.solver.empty()) base.solver = o.solver;
  const sim::ScenarioSet table4 =
      sim::LoadScenarioFile(o.assets_dir / "scenarios" / "table4_acc_baseline.toml");
  const auto table4_mpc = std::find_if(table4.combinations.begin(), table4.combinations.end(),
                                       [](const sim::Scenario& s) { return s.label == "CC-MPC"; });
  if (table4_mpc == table4.combinations.end()) {
    throw std::runtime_error("table4_acc_baseline.toml: no sweep row labelled \"CC-MPC\"");
  }
  const int base_runs = SensitivityRunsPerPoint(o.runs);
  Json out;
  out["about"] =
      "Sensitivity of the ACC hit rate (Table II scenario) to parameters the paper does not give; "
      "each point is a Monte Carlo batch with the tables' seed, so run k of every point has the same "
      "random numbers: hit rates with 95 % Wilson intervals, and differences paired run by run "
      "(Tango's score interval; impact speeds: paired t).";
  out["base_scenario"] = "table2_acc_factors.toml";
  out["runs_per_point"] = base_runs;
  out["seed"] = o.seed;
  out["risk"] = base.controller.risk;
  out["paired_method"] =
      "Tango (1998) score interval for the difference of paired proportions; paired t interval "
      "for the mean difference of impact speeds over the runs that hit at both";
  Json params = Json::array();
  for (const Parameter& p : Parameters(*table4_mpc)) {
    if (p.id == "lag") CheckLagValues(p, base);
    const int runs = base_runs * p.runs_factor;
    const auto chosen_it = std::find(p.values.begin(), p.values.end(), p.chosen);
    if (chosen_it == p.values.end())
      throw std::logic_error("sensitivity " + p.id + ": the chosen value is not a point");
    const std::size_t chosen = static_cast<std::size_t>(chosen_it - p.values.begin());
    std::vector<std::vector<Point>> pts(p.series.size());
    for (std::size_t k = 0; k < p.series.size(); ++k) {
      const Series& ser = p.series[k];
      for (std::size_t i = 0; i < p.values.size(); ++i) {
        if (ser.reference && i > 0) {
          Point copy = pts[k].front();
          copy.value = p.values[i];
          pts[k].push_back(std::move(copy));
          continue;
        }
        Point pt;
        pt.value = p.values[i];
        sim::Scenario s = base;
        ser.row(s);
        const double applied = ser.reference ? p.chosen : p.values[i];
        p.apply(s, applied);
        s.label = p.name + " = " + Num(applied) + " · " + ser.label;
        sim::McOptions mc;
        mc.runs = runs;
        mc.seed = o.seed;
        mc.jobs = o.jobs;
        mc.reuse = o.reuse;
        mc.progress_label = "sensitivity " + p.id + " " + Num(pt.value);
        // No batch folder: the rows come back in memory (the records runs.csv would hold),
        // and a folder per point would add three fsync'd writes per batch to the job.
        sim::McResult r = sim::RunMonteCarlo(s, mc, {});
        if (r.interrupted) return false;
        pt.runs = r.summary.runs;
        pt.hits = r.summary.hits;
        pt.hit_rate = r.summary.hit_rate;
        pt.lo = r.summary.hit_rate_ci95.lo;
        pt.hi = r.summary.hit_rate_ci95.hi;
        pt.rows = std::move(r.rows);
        pts[k].push_back(std::move(pt));
      }
    }
    if (!root) continue;  // the rows are rank 0's: it alone pairs, draws and writes
    // Paired against the series' point at the chosen value (the same runs).
    for (std::size_t k = 0; k < p.series.size(); ++k) {
      if (p.series[k].reference) continue;
      for (std::size_t i = 0; i < p.values.size(); ++i) {
        if (i == chosen) continue;
        Point& pt = pts[k][i];
        pt.paired = results::PairRuns(pt.rows, pts[k][chosen].rows);
        if (pt.paired->hits.n() > 0) pt.vs_chosen = results::PairedProportionDifference(pt.paired->hits);
        if (pt.paired->impact_speed_differences_mps.size() >= 2) {
          std::vector<double> kph = pt.paired->impact_speed_differences_mps;
          for (double& v : kph) v *= 3.6;
          pt.impact_kph_vs_chosen = results::PairedMeanDifference(kph);
        }
      }
    }
    // The ordering question: the first series against the second at each value.
    std::vector<OrderingPoint> ordering;
    if (p.series.size() >= 2) {
      for (std::size_t i = 0; i < p.values.size(); ++i) {
        const results::PairedRuns pr = results::PairRuns(pts[0][i].rows, pts[1][i].rows);
        if (pr.hits.n() == 0) continue;
        ordering.push_back({p.values[i], pr.hits, results::PairedProportionDifference(pr.hits)});
      }
    }
    Json jp;
    jp["id"] = p.id;
    jp["name"] = p.name;
    jp["unit"] = p.unit;
    jp["key"] = p.key;
    jp["chosen"] = p.chosen;
    jp["why"] = p.why;
    jp["runs_per_point"] = runs;
    Json js = Json::array();
    for (std::size_t k = 0; k < p.series.size(); ++k) {
      Json points = Json::array();
      for (const Point& pt : pts[k]) {
        Json jpt = {{"value", pt.value},
                    {"runs", pt.runs},
                    {"hits", pt.hits},
                    {"hit_rate", pt.hit_rate},
                    {"hit_rate_ci95", {pt.lo, pt.hi}}};
        if (pt.vs_chosen) {
          Json v = CountsJson(pt.paired->hits, "point_only", "chosen_only");
          v.update(DifferenceJson(*pt.vs_chosen));
          Json speed = nullptr;
          if (pt.impact_kph_vs_chosen) {
            speed = {{"pairs", pt.impact_kph_vs_chosen->n}};
            speed.update(DifferenceJson(*pt.impact_kph_vs_chosen));
          }
          v["impact_speed_kph"] = speed;
          jpt["vs_chosen"] = v;
        } else {
          jpt["vs_chosen"] = nullptr;
        }
        points.push_back(jpt);
      }
      js.push_back({{"label", p.series[k].label}, {"reference", p.series[k].reference}, {"points", points}});
    }
    jp["series"] = js;
    if (!ordering.empty()) {
      Json jo;
      jo["first"] = p.series[0].label;
      jo["second"] = p.series[1].label;
      Json op = Json::array();
      for (const OrderingPoint& x : ordering) {
        Json e = {{"value", x.value}};
        e.update(CountsJson(x.counts, "first_only", "second_only"));
        e.update(DifferenceJson(x.difference));
        op.push_back(e);
      }
      jo["points"] = op;
      jo["verdict"] = OrderingVerdict(p, ordering, runs);
      jp["ordering"] = jo;
    }
    jp["message"] = Message(p, pts, chosen, ordering, runs);
    render::SensitivityPlot plot;
    plot.title = "Hit rate vs " + p.name + " (" + std::to_string(runs) + " runs per point)";
    plot.x_label = p.name + " [" + p.unit + "]";
    plot.chosen = p.chosen;
    plot.risk = base.controller.risk;
    for (std::size_t k = 0; k < p.series.size(); ++k) {
      render::SensitivitySeries s;
      s.label = p.series[k].label;
      for (std::size_t i = 0; i < pts[k].size(); ++i) {
        const Point& pt = pts[k][i];
        s.value.push_back(pt.value);
        s.hit_rate.push_back(pt.hit_rate);
        s.ci95_low.push_back(pt.lo);
        s.ci95_high.push_back(pt.hi);
        if (p.series[k].reference) continue;
        const results::Difference d = i == chosen
                                          ? results::Difference{}
                                          : pt.vs_chosen.value_or(results::Difference{NAN, {NAN, NAN}, 0});
        s.difference.push_back(d.estimate);
        s.difference_low.push_back(d.ci.lo);
        s.difference_high.push_back(d.ci.hi);
      }
      plot.series.push_back(std::move(s));
    }
    const std::string png = "sensitivity_" + p.id + ".png";
    render::DrawSensitivityFigure(plot, dir / png);
    jp["figure"] = png;
    params.push_back(jp);
  }
  out["parameters"] = params;
  if (root) results::WriteFileAtomic(dir / "sensitivity.json", out.dump(2) + "\n");
  return true;
}

}  // namespace fasp::app
