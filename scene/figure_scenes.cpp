// Scenes of the paper's figures (see builders.h): Fig. 2 GP regression (prior (8)-(10),
// posterior (16)), Fig. 3 an AEB run (safe speed envelope from the bound m_lower (37) the
// controller used), Fig. 4 an ACC run (posterior bounds (37)-(38), camera confidence
// (11)-(12)), and the calibration suite's points.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "gp/friction_field.h"
#include "gp/normal.h"
#include "scene/bands.h"
#include "scene/builders.h"

namespace fasp::scene {

// ---- Fig. 2 ---------------------------------------------------------------------------------

GpRegressionScene BuildGpRegressionScene(const sim::SurveyResult& survey) {
  if (survey.truth.mu.empty()) throw std::invalid_argument("BuildGpRegressionScene: survey.truth is empty");
  gp::FrictionModelOptions opt = survey.prior;
  opt.observations = survey.bins;
  const gp::FrictionField prior_field(survey.prior);
  const gp::FrictionField field(opt);
  const double s0 = survey.truth.start_m;
  const double s1 =
      survey.truth.start_m + survey.truth.step_m * static_cast<double>(survey.truth.mu.size() - 1);
  // The surveyed stretch: up to 25 m beyond the last bin (the rest is prior only).
  double last_bin = s0;
  for (const auto& b : survey.bins) last_bin = std::max(last_bin, b.at_m);
  const double s_end = survey.bins.empty() ? s1 : std::min(s1, last_bin + 25.0);
  const std::vector<double> s = Linspace(s0, s_end, 600);

  GpRegressionScene sc;
  sc.x = {s0, s_end};
  sc.truth = TrueFriction(survey.truth, s);
  sc.prior_mean.x = s;
  for (double x : s) sc.prior_mean.y.push_back(prior_field.PriorMean(x));
  sc.prior_bounds = EnvelopeBand(opt.envelope, s, BandKind::kPriorBounds);
  sc.posterior = PosteriorBand(field.Posterior(s0), s, 0.95, &sc.posterior_mean);
  const double z = gp::NormalQuantile(0.5 * (1.0 + sc.posterior.level));
  for (const auto& b : survey.bins) {
    sc.bins.x.push_back(b.at_m);
    sc.bins.y.push_back(b.mu);
    sc.bins.lower.push_back(b.mu - z * b.noise_std);
    sc.bins.upper.push_back(b.mu + z * b.noise_std);
  }
  return sc;
}

// ---- Fig. 3 ---------------------------------------------------------------------------------

AebRunScene BuildAebRunScene(const sim::RunLog& log, const sim::Scenario& scenario) {
  if (log.samples.empty()) throw std::invalid_argument("BuildAebRunScene: log has no plant samples");
  const double g = gp::kGravity_mps2;
  AebRunScene sc;
  sc.stop_m = scenario.aeb.stop_at_m;
  sc.braking_start_m = scenario.aeb.braking_start_m;
  sc.hit = log.metrics.hit;
  sc.risk = scenario.controller.risk;
  sc.impact_speed_mps = log.metrics.impact_speed_mps;
  for (const auto& p : log.samples) {
    sc.speed.x.push_back(p.position_m);
    sc.speed.y.push_back(p.speed_mps);
    sc.accel.y.push_back(p.accel_mps2);
    sc.command.y.push_back(p.command_mps2);
  }
  sc.accel.x = sc.command.x = sc.speed.x;
  const double x0 = sc.speed.x.front(), x1 = std::max(sc.speed.x.back(), sc.stop_m) + 5.0;
  sc.x = {x0, x1};
  // Safe speed envelope from the bound the controller used: the speed from which a full
  // stop at deceleration g·m_lower ends at the stop point, √(2 g m_lower (s_stop − s)).
  sc.safe_speed.kind = BandKind::kSafeSpeed;
  for (const auto& c : log.controls) {
    if (c.plan.empty()) continue;
    const double mu = c.plan.front().mu_lower;
    sc.safe_speed.x.push_back(c.position_m);
    sc.safe_speed.lower.push_back(0.0);
    sc.safe_speed.upper.push_back(
        std::sqrt(2.0 * g * std::max(0.0, mu) * std::max(0.0, sc.stop_m - c.position_m)));
    sc.bound.x.push_back(c.position_m);
    sc.bound.y.push_back(mu);
  }
  // MPC predictions every 10 m (the first update at or after each multiple of 10 m).
  for (double mark = std::ceil(x0 / 10.0) * 10.0; mark <= x1; mark += 10.0) {
    for (const auto& c : log.controls) {
      if (c.position_m < mark || c.plan.empty()) continue;
      if (c.position_m > mark + 10.0) break;
      Polyline p;
      for (const auto& n : c.plan) {
        p.x.push_back(n.s_m);
        p.y.push_back(n.speed_mps);
      }
      sc.predictions.push_back(std::move(p));
      break;
    }
  }
  const std::vector<double> fs = Linspace(x0, x1, 800);
  sc.envelope = EnvelopeBand(scenario.friction.envelope, fs);
  sc.truth = TrueFriction(log.true_friction, fs);
  return sc;
}

// ---- Fig. 4 ---------------------------------------------------------------------------------

AccRunScene BuildAccRunScene(const sim::RunLog& log, const sim::Scenario& scenario) {
  if (log.samples.size() < 5)
    throw std::invalid_argument("BuildAccRunScene: log has fewer than 5 plant samples");
  const gp::FrictionField field(scenario.friction);
  const double risk = scenario.controller.risk;
  const double view = scenario.friction.camera.view_distance_m;
  std::vector<const sim::PlantSample*> snap;
  for (int k = 0; k < 5; ++k) {
    const std::size_t i = (log.samples.size() - 1) * static_cast<std::size_t>(k) / 4;
    snap.push_back(&log.samples[i]);
  }
  double x0 = log.samples.front().position_m - 5.0;
  double x1 = x0 + 10.0;
  for (const auto& p : log.samples) {
    x1 = std::max(x1, std::isfinite(p.lead_position_m) ? p.lead_position_m + 10.0 : p.position_m + 10.0);
  }
  x1 = std::max(x1, snap.back()->position_m + view);

  AccRunScene sc;
  sc.x = {x0, x1};
  sc.risk = risk;
  const std::vector<double> fs = Linspace(x0, x1, 900);
  sc.envelope = EnvelopeBand(scenario.friction.envelope, fs);
  sc.truth = TrueFriction(log.true_friction, fs);
  for (const sim::PlantSample* p : snap) {
    AccSnapshot s;
    s.time_s = p->time_s;
    s.ego = {p->position_m, p->speed_mps, p->accel_mps2};
    if (std::isfinite(p->lead_position_m)) s.lead = VehiclePose{p->lead_position_m, p->lead_speed_mps, kNaN};
    s.gap_m = p->gap_m;
    const double ego = p->position_m;
    s.posterior_bounds =
        PosteriorBoundsBand(field.Posterior(ego), Linspace(ego, std::min(x1, ego + view), 200), risk);
    s.camera.x = Linspace(ego, std::min(x1, ego + 1.5 * view), 200);
    for (double x : s.camera.x) s.camera.y.push_back(scenario.friction.camera.At(x - ego));
    sc.snapshots.push_back(std::move(s));
  }
  return sc;
}

// ---- Calibration suite ---------------------------------------------------------------------

std::vector<CalibrationSuitePoint> BuildCalibrationSuitePoints(const std::vector<sim::CalibrationRow>& rows) {
  std::vector<CalibrationSuitePoint> out;
  out.reserve(rows.size());
  for (const auto& r : rows) {
    out.push_back(CalibrationSuitePoint{.road = r.road,
                                        .acc = r.mode == "acc",
                                        .risk = r.risk,
                                        .hit_rate = r.hit_rate,
                                        .ci95_low = r.ci95_low,
                                        .ci95_high = r.ci95_high,
                                        .hits = r.hits,
                                        .runs = r.runs,
                                        .holds = r.holds});
  }
  return out;
}

}  // namespace fasp::scene
