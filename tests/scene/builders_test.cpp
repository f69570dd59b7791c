// Scene builders (scene/builders.h): the data render draws, checked against independent
// computations — posterior bands against the dense GP regression of tests/gp/reference_field.h
// (explicit matrix inverse, z written as a number), envelopes against the sigmoid sums of the
// same reference, vehicle poses against the log sample found by a linear scan, counts of
// markers and cells against the inputs.
#include "scene/builders.h"

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "scene/bands.h"
#include "sim/run/closed_loop.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/friction_survey.h"
#include "tests/gp/reference_field.h"

namespace fs = std::filesystem;
using namespace fasp;

namespace {

constexpr double kZ975 = 1.959963984540054;  // Φ⁻¹(0.975)
constexpr double kZ90 = 1.2815515655446004;  // Φ⁻¹(0.90)

sim::Scenario LoadScenario(const std::string& file) {
  sim::Scenario s = sim::LoadScenarioFile(fs::path(FASP_SOURCE_DIR) / "assets" / "scenarios" / file).base;
  s.solver = "fast";
  return s;
}

sim::RunLog Run(const sim::Scenario& s) {
  gp::FrictionField field(s.friction);
  sim::ClosedLoop loop(s, field);
  return loop.Run(7, 0, sim::RunOptions{});
}

/// The last sample at or before t, by a linear scan (the builder bisects).
const sim::PlantSample& SampleAtOrBefore(const sim::RunLog& log, double t) {
  const sim::PlantSample* best = &log.samples.front();
  for (const auto& p : log.samples) {
    if (p.time_s <= t) best = &p;
  }
  return *best;
}

}  // namespace

TEST_CASE(
    "Fig. 2 scene: posterior band is the dense GP posterior mean ± 1.96 σ, bins and prior bounds as given") {
  const sim::SurveyResult survey = sim::RunFrictionSurvey(sim::SurveyOptions{});
  REQUIRE(survey.bins.size() >= 5);
  const scene::GpRegressionScene sc = scene::BuildGpRegressionScene(survey);
  gp::FrictionModelOptions opt = survey.prior;
  opt.observations = survey.bins;
  // The reference's z is the prior's z_{(1+c)/2}; the survey prior uses c = 0.95.
  REQUIRE(opt.confidence_level == 0.95);
  const gp::reference::Field ref{opt, kZ975, sc.x.min};

  REQUIRE(sc.posterior.x.size() == 600);
  CHECK(sc.posterior.kind == scene::BandKind::kPosterior);
  CHECK(sc.posterior.level == 0.95);
  CHECK(sc.posterior.x.front() == sc.x.min);
  CHECK(sc.posterior.x.back() == Approx(sc.x.max));
  for (std::size_t i = 0; i < sc.posterior.x.size(); i += 37) {
    const double s = sc.posterior.x[i];
    INFO("s = " << s);
    const double m = ref.PostMean(s), sd = std::sqrt(std::max(0.0, ref.PostCov(s, s)));
    CHECK(sc.posterior_mean.y[i] == Approx(m).margin(1e-9));
    CHECK(sc.posterior.lower[i] == Approx(m - kZ975 * sd).margin(1e-7));
    CHECK(sc.posterior.upper[i] == Approx(m + kZ975 * sd).margin(1e-7));
    CHECK(sc.prior_bounds.lower[i] == Approx(ref.Lower(s)).margin(1e-12));
    CHECK(sc.prior_bounds.upper[i] == Approx(ref.Upper(s)).margin(1e-12));
    CHECK(sc.prior_mean.y[i] == Approx(ref.Mean(s)).margin(1e-12));
    CHECK(sc.truth.y[i] == survey.truth.At(s));
  }
  // The data pull the posterior inside the prior bounds where they are (the 5 m bins).
  const double s_mid = survey.bins[survey.bins.size() / 2].at_m;
  std::size_t j = 0;
  while (sc.posterior.x[j] < s_mid) ++j;
  CHECK(sc.posterior.upper[j] - sc.posterior.lower[j] <
        0.5 * (sc.prior_bounds.upper[j] - sc.prior_bounds.lower[j]));

  REQUIRE(sc.bins.size() == survey.bins.size());
  REQUIRE(sc.bins.lower.size() == survey.bins.size());
  for (std::size_t i = 0; i < survey.bins.size(); ++i) {
    CHECK(sc.bins.x[i] == survey.bins[i].at_m);
    CHECK(sc.bins.y[i] == survey.bins[i].mu);
    CHECK(sc.bins.upper[i] - sc.bins.lower[i] == Approx(2.0 * kZ975 * survey.bins[i].noise_std));
  }
  // Up to 25 m beyond the last bin.
  double last = 0.0;
  for (const auto& b : survey.bins) last = std::max(last, b.at_m);
  CHECK(sc.x.max <= last + 25.0 + 1e-9);
  CHECK_THROWS_AS(scene::BuildGpRegressionScene(sim::SurveyResult{}), std::invalid_argument);
}

TEST_CASE(
    "Fig. 3 scene: traces are the logged samples, the safe speed is the stop from m_lower, one plan per 10 "
    "m") {
  const sim::Scenario s = LoadScenario("aeb_damp_asphalt.toml");
  const sim::RunLog log = Run(s);
  const scene::AebRunScene sc = scene::BuildAebRunScene(log, s);
  REQUIRE(sc.speed.x.size() == log.samples.size());
  for (std::size_t i = 0; i < log.samples.size(); i += 97) {
    CHECK(sc.speed.x[i] == log.samples[i].position_m);
    CHECK(sc.speed.y[i] == log.samples[i].speed_mps);
    CHECK(sc.accel.y[i] == log.samples[i].accel_mps2);
    CHECK(sc.command.y[i] == log.samples[i].command_mps2);
  }
  CHECK(sc.stop_m == s.aeb.stop_at_m);
  CHECK(sc.x.min == log.samples.front().position_m);
  CHECK(sc.x.max == std::max(log.samples.back().position_m, s.aeb.stop_at_m) + 5.0);
  // Safe speed: a full stop at g·m_lower from v_safe ends exactly at the stop point.
  std::size_t with_plan = 0;
  for (const auto& c : log.controls) with_plan += !c.plan.empty();
  REQUIRE(sc.safe_speed.x.size() == with_plan);
  REQUIRE(with_plan > 0);
  for (std::size_t i = 0; i < with_plan; ++i) {
    const double d = s.aeb.stop_at_m - sc.safe_speed.x[i];
    if (d <= 0.0 || sc.bound.y[i] <= 0.0) {
      CHECK(sc.safe_speed.upper[i] == 0.0);
      continue;
    }
    const double v = sc.safe_speed.upper[i];
    CHECK(v * v / (2.0 * 9.81 * sc.bound.y[i]) == Approx(d).epsilon(1e-12));
    CHECK(sc.safe_speed.lower[i] == 0.0);
  }
  // Predictions: each one is a logged plan, at most one per 10 m of road, in order.
  REQUIRE(!sc.predictions.empty());
  CHECK(sc.predictions.size() <= static_cast<std::size_t>((sc.x.max - sc.x.min) / 10.0) + 2);
  double prev = -1e300;
  for (const auto& p : sc.predictions) {
    bool found = false;
    for (const auto& c : log.controls) {
      if (!c.plan.empty() && c.plan.front().s_m == p.x.front() && c.plan.size() == p.x.size() &&
          c.plan.back().speed_mps == p.y.back()) {
        found = true;
        break;
      }
    }
    CHECK(found);
    CHECK(std::floor(p.x.front() / 10.0) > std::floor(prev / 10.0) - 1e-9);
    prev = p.x.front();
  }
  // Envelope against the reference sigmoid sums; truth from the run's realisation.
  const gp::reference::Field ref{s.friction, kZ975, 0.0};
  REQUIRE(sc.envelope.x.size() == 800);
  for (std::size_t i = 0; i < 800; i += 61) {
    CHECK(sc.envelope.lower[i] == Approx(ref.Lower(sc.envelope.x[i])).margin(1e-12));
    CHECK(sc.envelope.upper[i] == Approx(ref.Upper(sc.envelope.x[i])).margin(1e-12));
    CHECK(sc.truth.y[i] == log.true_friction.At(sc.truth.x[i]));
  }
  CHECK(sc.hit == log.metrics.hit);
}

TEST_CASE(
    "Fig. 4 scene: five snapshots at the logged poses, posterior bounds (37)-(38) as the dense reference") {
  const sim::Scenario s = LoadScenario("acc_snow_ice.toml");
  const sim::RunLog log = Run(s);
  const scene::AccRunScene sc = scene::BuildAccRunScene(log, s);
  REQUIRE(sc.snapshots.size() == 5);
  REQUIRE(s.controller.risk == 0.1);
  const std::size_t n = log.samples.size();
  for (int k = 0; k < 5; ++k) {
    INFO("snapshot " << k);
    const scene::AccSnapshot& a = sc.snapshots[k];
    const sim::PlantSample& p = log.samples[(n - 1) * k / 4];
    CHECK(a.time_s == p.time_s);
    CHECK(a.ego.s_m == p.position_m);
    CHECK(a.ego.speed_mps == p.speed_mps);
    REQUIRE(a.lead.has_value() == std::isfinite(p.lead_position_m));
    if (a.lead) {
      CHECK(a.lead->s_m == p.lead_position_m);
      CHECK(a.lead->s_m - a.ego.s_m == Approx(p.gap_m).margin(1e-9));
    }
    // Posterior bounds over the camera range seen from the ego.
    const gp::reference::Field ref{s.friction, kZ975, p.position_m};
    const scene::Band& b = a.posterior_bounds;
    CHECK(b.kind == scene::BandKind::kPosteriorBounds);
    CHECK(b.level == 0.1);
    REQUIRE(b.x.size() == 200);
    CHECK(b.x.front() == p.position_m);
    CHECK(b.x.back() == Approx(std::min(sc.x.max, p.position_m + s.friction.camera.view_distance_m)));
    for (std::size_t i = 0; i < b.x.size(); i += 23) {
      const double m = ref.PostMean(b.x[i]), sd = std::sqrt(std::max(0.0, ref.PostCov(b.x[i], b.x[i])));
      CHECK(b.lower[i] == Approx(m - kZ90 * sd).margin(1e-7));
      CHECK(b.upper[i] == Approx(m + kZ90 * sd).margin(1e-7));
      CHECK(a.camera.y[i] == Approx(ref.Camera(a.camera.x[i])).margin(1e-12));
    }
  }
  CHECK(sc.envelope.x.size() == 900);
  CHECK_THROWS_AS(scene::BuildAccRunScene(sim::RunLog{}, s), std::invalid_argument);
}

TEST_CASE(
    "frame scene: poses at the logged sample of time t, cells of true friction, the envelope band first") {
  const sim::Scenario s = LoadScenario("acc_snow_ice.toml");
  const sim::RunLog log = Run(s);
  const scene::RunFrameSource frames(log, s);
  CHECK(frames.end_time_s() == log.samples.back().time_s);
  const gp::reference::Field ref{s.friction, kZ975, 0.0};
  for (double t : {0.0, 0.37, 0.5 * log.samples.back().time_s + 0.013, log.samples.back().time_s}) {
    INFO("t = " << t);
    const scene::FrameScene f = frames.At(t);
    const sim::PlantSample& p = SampleAtOrBefore(log, t);
    CHECK(f.time_s == p.time_s);
    CHECK_FALSE(f.aeb);
    CHECK(f.ego.s_m == p.position_m);
    CHECK(f.ego.speed_mps == p.speed_mps);
    CHECK(f.ego.accel_mps2 == p.accel_mps2);
    REQUIRE(f.lead.has_value() == std::isfinite(p.lead_position_m));
    if (f.lead) CHECK(f.lead->s_m == p.lead_position_m);
    CHECK(f.road_x.min < f.ego.s_m);
    CHECK(f.road_x.max > f.ego.s_m);
    // 0.5 m cells over the road window, coloured by the truth at their centres.
    REQUIRE(f.cell_edges_m.size() == f.cell_mu.size() + 1);
    CHECK(f.cell_mu.size() == static_cast<std::size_t>((f.road_x.max - f.road_x.min) / 0.5));
    for (std::size_t i = 0; i < f.cell_mu.size(); i += 31) {
      CHECK(f.cell_edges_m[i + 1] - f.cell_edges_m[i] == Approx(0.5));
      CHECK(f.cell_mu[i] == log.true_friction.At(0.5 * (f.cell_edges_m[i] + f.cell_edges_m[i + 1])));
    }
    REQUIRE(f.friction_bands.size() == 1);
    const scene::Band& env = f.friction_bands.front();
    CHECK(env.kind == scene::BandKind::kEnvelope);
    for (std::size_t i = 0; i < env.x.size(); i += 40) {
      CHECK(env.lower[i] == Approx(ref.Lower(env.x[i])).margin(1e-12));
      CHECK(env.upper[i] == Approx(ref.Upper(env.x[i])).margin(1e-12));
      CHECK(env.upper[i] <= f.friction_y.max);
    }
    // Traces so far end at the current sample.
    CHECK(f.speed_so_far.x.back() == p.position_m);
    CHECK(f.accel.x.back() <= t + 1e-12);
    CHECK(f.accel.x.size() == f.command.x.size());
    CHECK(f.speed_y.max >= s.initial_speed_mps);
    for (double v : f.lead_speed_so_far.y) CHECK(v <= f.speed_y.max);
  }
  CHECK_THROWS_AS(scene::RunFrameSource(sim::RunLog{}, s), std::invalid_argument);
}

TEST_CASE(
    "frame scene of an AEB run: the stop point, no lead, the plan and its tail bound from the control update "
    "in force") {
  const sim::Scenario s = LoadScenario("aeb_damp_asphalt.toml");
  const sim::RunLog log = Run(s);
  REQUIRE(log.controls.size() > 3);
  const sim::ControlRecord& c = log.controls[log.controls.size() / 2];
  const scene::FrameScene f = scene::BuildFrameScene(log, s, c.time_s);
  CHECK(f.aeb);
  REQUIRE(f.stop_m.has_value());
  CHECK(*f.stop_m == s.aeb.stop_at_m);
  CHECK_FALSE(f.lead.has_value());
  CHECK(f.mode == fasp::results::ToString(c.mode));
  CHECK(f.plan_speed.x.size() == c.plan.size());
  CHECK(f.plan_mu_lower.y.size() == c.plan.size());
  CHECK(f.tail_from_m.has_value() == c.has_tail);
  if (!c.plan.empty()) CHECK(f.plan_mu_lower.y.front() == c.plan.front().mu_lower);
  // Before the first control update: no mode, no plan.
  const scene::FrameScene f0 = scene::BuildFrameScene(log, s, log.controls.front().time_s - 1e-6);
  CHECK(f0.mode.empty());
  CHECK(f0.plan_speed.empty());
}

TEST_CASE(
    "frame scene of an ACC hit: the plan and tail bound at every update that has them, the reason where "
    "none") {
  // The report's ACC hit (fasp paper: seed 1, run 1 of Table II's first row, which is this
  // scenario): tail updates that solve, tail updates that fall back to full braking (the
  // problem is infeasible), then the full-braking mode.
  const sim::Scenario s = LoadScenario("acc_snow_ice.toml");
  gp::FrictionField field(s.friction);
  sim::ClosedLoop loop(s, field);
  const sim::RunLog log = loop.Run(sim::MixSeed(1, 1), 1, sim::RunOptions{});
  REQUIRE(log.metrics.hit);
  int solved = 0, fallback = 0, full_braking = 0;
  for (const sim::ControlRecord& c : log.controls) {
    INFO("t = " << c.time_s << ", mode " << fasp::results::ToString(c.mode));
    const scene::FrameScene f = scene::BuildFrameScene(log, s, c.time_s);
    REQUIRE(f.mode == fasp::results::ToString(c.mode));
    // The plan of the update, node for node.
    REQUIRE(f.plan_speed.x.size() == c.plan.size());
    for (std::size_t i = 0; i < c.plan.size(); ++i) {
      CHECK(f.plan_speed.x[i] == c.plan[i].s_m);
      CHECK(f.plan_speed.y[i] == c.plan[i].speed_mps);
    }
    // The tail bound whenever the tail is active, at the horizon end s + S.
    REQUIRE(f.tail_bound.has_value() == (c.has_tail && std::isfinite(c.terminal_speed_bound_mps)));
    if (f.tail_bound) {
      CHECK(f.tail_bound->first == Approx(c.position_m + s.controller.horizon_m).margin(1e-9));
      CHECK(f.tail_bound->second == c.terminal_speed_bound_mps);
      if (!c.plan.empty()) CHECK(f.tail_bound->first == Approx(c.plan.back().s_m).margin(1e-9));
    }
    using fasp::results::ControlMode;
    using fasp::results::SolverStatus;
    if ((c.mode == ControlMode::kTail || c.mode == ControlMode::kInHorizonStop) && !c.fallback) {
      ++solved;
      CHECK_FALSE(f.plan_speed.empty());
      CHECK(f.plan_mu_lower.y.size() == c.plan.size());
      CHECK(f.no_plan_reason.empty());
    } else if (c.fallback) {
      ++fallback;
      CHECK(f.plan_speed.empty());
      const char* why = c.status == SolverStatus::kInfeasible       ? "infeasible"
                        : c.status == SolverStatus::kIterationLimit ? "iteration limit"
                        : c.status == SolverStatus::kNonFinite      ? "non-finite values"
                                                                    : "solver failure";
      REQUIRE(f.no_plan_reason.size() == 2);
      CHECK(f.no_plan_reason[0] == std::string("no MPC plan: ") + why);
      CHECK(f.no_plan_reason[1] == "→ full-braking fallback");
    } else if (c.mode == ControlMode::kFullBraking) {
      ++full_braking;
      CHECK(f.plan_speed.empty());
      REQUIRE(f.no_plan_reason.size() == 2);
      CHECK(f.no_plan_reason[0] == "no MPC plan: full braking");
      const bool short_distance = c.available_distance_m < s.controller.full_braking_below_m;
      CHECK((f.no_plan_reason[1].rfind("(S*_eff ", 0) == 0) == short_distance);
    }
  }
  CHECK(solved > 0);
  CHECK(fallback > 0);
  CHECK(full_braking > 0);
  // Frame 300 of the report's sequence (t = 10 s at 30 fps), a fallback in tail mode: no
  // plan, the tail bound at the horizon end, the reason in the legend.
  const scene::FrameScene f300 = scene::BuildFrameScene(log, s, 300 / 30.0);
  CHECK(f300.mode == "tail");
  CHECK(f300.tail_bound.has_value());
  CHECK(f300.no_plan_reason.size() == (f300.plan_speed.empty() ? 2u : 0u));
}

TEST_CASE("bands: a posterior band is mean ± z σ of the field, bad levels are refused") {
  gp::FrictionModelOptions o;
  o.envelope.lower = 0.3;
  o.envelope.upper = 0.8;
  o.observations = {{10.0, 0.5, 0.02}, {20.0, 0.45, 0.02}};
  const gp::FrictionField field(o);
  const std::vector<double> s = scene::Linspace(0.0, 40.0, 41);
  CHECK(s[1] == 1.0);
  scene::Polyline mean;
  const scene::Band b = scene::PosteriorBand(field.Posterior(0.0), s, 0.95, &mean);
  const gp::reference::Field ref{o, kZ975, 0.0};
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double m = ref.PostMean(s[i]), sd = std::sqrt(std::max(0.0, ref.PostCov(s[i], s[i])));
    CHECK(mean.y[i] == Approx(m).margin(1e-9));
    CHECK(b.lower[i] == Approx(m - kZ975 * sd).margin(1e-7));
    CHECK(b.upper[i] == Approx(m + kZ975 * sd).margin(1e-7));
  }
  CHECK_THROWS_WITH(scene::PosteriorBand(field.Posterior(0.0), s, 1.0), Catch::Contains("level"));
  CHECK_THROWS_AS(scene::Linspace(0.0, 1.0, 1), std::invalid_argument);
  const scene::Polyline none = scene::TrueFriction(gp::FrictionProfile{}, s);
  CHECK(std::isnan(none.y.front()));
}
