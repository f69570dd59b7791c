// The supervisor under a mixture prior (controller::PriorModel::kMixture,
// docs/misclassification.md): node bounds (37), the tail (32) and full_stop's cruise caps take
// the mixture's quantiles, each checked against an independent computation (a dense scan of
// the mixture CDF, a bisection on full_stop's condition); one class, or kStated, is the
// stated planner bit for bit.
#include <algorithm>
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "controller/shared_road.h"
#include "controller/supervisor.h"
#include "gp/friction_field.h"
#include "gp/normal.h"

namespace fc = fasp::controller;
namespace fg = fasp::gp;

namespace {

constexpr double kVf = 5.0 / 3.6;

fg::FrictionModelOptions Class(double lower, double upper) {
  fg::FrictionModelOptions o;
  o.envelope.lower = lower;
  o.envelope.upper = upper;
  o.length_scale_m = 15.0;
  return o;
}

fc::StoppingRequirement Cruise() {
  fc::StoppingRequirement r;
  r.kind = fc::StoppingRequirement::Kind::kConstantDistance;
  r.distance_m = 30.0;
  return r;
}

// Mixture CDF of normals, written out here (not gp's).
double Cdf(const std::vector<double>& w, const std::vector<double>& m, const std::vector<double>& sd,
           double x) {
  double f = 0.0;
  for (std::size_t k = 0; k < w.size(); ++k)
    f += w[k] * 0.5 * std::erfc(-(x - m[k]) / (sd[k] * std::sqrt(2.0)));
  return f;
}

// The largest x with Cdf <= p by bisection on [a, b].
double QuantileByBisection(const std::vector<double>& w, const std::vector<double>& m,
                           const std::vector<double>& sd, double p, double a, double b) {
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (a + b);
    (Cdf(w, m, sd, mid) <= p ? a : b) = mid;
  }
  return a;
}

}  // namespace

TEST_CASE("mixture planner: node bounds are the mixture's pointwise quantile, the tail its work quantile") {
  const fg::FrictionField damp(Class(0.6, 1.0)), ice(Class(0.1, 0.3));
  fc::SupervisorOptions o;  // the paper's braking model: node bounds (37) and the tail (32)
  o.prior_model = fc::PriorModel::kMixture;
  fc::Supervisor sup(o, damp, fc::MakeSolver("fast"));
  const std::vector<double> w = {0.8, 0.2};
  sup.SetClasses({&damp, &ice}, w);
  REQUIRE(sup.mixture());
  const double s0 = 10.0;
  const auto& out = sup.Update({s0, 12.0, 0.0, false}, Cruise());
  REQUIRE(out.tail.active);
  const fc::MpcProblem& p = sup.problem();
  for (int i = 0; i <= p.intervals; i += 5) {
    const double x = s0 + i * p.step_m;
    const std::vector<double> m = {damp.PosteriorMean(x, s0), ice.PosteriorMean(x, s0)};
    const std::vector<double> sd = {damp.PosteriorStd(x, s0), ice.PosteriorStd(x, s0)};
    const double expect = QuantileByBisection(w, m, sd, o.risk, -1.0, 2.0);
    CHECK(p.mu_lower[i] == Approx(std::max(0.0, expect)).margin(1e-9));
    CHECK(p.mu_lower[i] < damp.Lower(x, s0, o.risk));  // the stated bound is far higher
  }
  const fg::WorkStats wd = damp.Work(out.tail.from_m, out.tail.to_m, s0),
                      wi = ice.Work(out.tail.from_m, out.tail.to_m, s0);
  const double k = QuantileByBisection(w, {wd.mean_J_per_kg, wi.mean_J_per_kg},
                                       {wd.std_J_per_kg, wi.std_J_per_kg}, o.risk, -500.0, 1000.0);
  CHECK(out.tail.terminal_speed_sq_bound == Approx(kVf * kVf + 2.0 * k).epsilon(1e-9));
  CHECK(out.tail.work.mean_J_per_kg == Approx(wd.mean_J_per_kg).epsilon(1e-12));  // the logged work: stated
}

TEST_CASE("mixture planner: one live class or the stated model is the stated planner bit for bit") {
  const fg::FrictionField damp(Class(0.6, 1.0)), ice(Class(0.1, 0.3));
  for (fc::BrakingModel b : {fc::BrakingModel::kPaper, fc::BrakingModel::kFullStop}) {
    fc::SupervisorOptions o;
    o.braking_model = b;
    fc::Supervisor plain(o, damp, fc::MakeSolver("fast"));
    fc::SupervisorOptions om = o;
    om.prior_model = fc::PriorModel::kMixture;
    fc::Supervisor zero(om, damp, fc::MakeSolver("fast"));
    zero.SetClasses({&damp, &ice}, {1.0, 0.0});
    fc::Supervisor stated(o, damp, fc::MakeSolver("fast"));  // kStated with live classes
    stated.SetClasses({&damp, &ice}, {0.8, 0.2});
    CHECK_FALSE(zero.mixture());
    CHECK_FALSE(stated.mixture());
    for (double s : {0.0, 3.0, 7.5}) {
      const auto a = plain.Update({s, 15.0, 0.0, false}, Cruise());
      const auto z = zero.Update({s, 15.0, 0.0, false}, Cruise());
      const auto t = stated.Update({s, 15.0, 0.0, false}, Cruise());
      CHECK(a.command_mps2 == z.command_mps2);
      CHECK(a.command_mps2 == t.command_mps2);
      CHECK(a.tail.terminal_speed_sq_bound == z.tail.terminal_speed_sq_bound);
      CHECK(plain.problem().mu_lower == zero.problem().mu_lower);
      CHECK(plain.problem().max_speed_mps == stated.problem().max_speed_mps);
    }
  }
}

TEST_CASE("mixture planner: a class that alone keeps weight is planned with, the stated one ruled out") {
  const fg::FrictionField damp(Class(0.6, 1.0)), ice(Class(0.1, 0.3));
  fc::SupervisorOptions o;
  o.prior_model = fc::PriorModel::kMixture;
  fc::Supervisor sup(o, damp, fc::MakeSolver("fast"));
  sup.SetClasses({&damp, &ice}, {0.0, 1.0});  // e.g. the class posterior after observations of ice
  REQUIRE(sup.mixture());
  const double s0 = 5.0;
  sup.Update({s0, 8.0, 0.0, false}, Cruise());
  for (int i = 0; i <= sup.problem().intervals; i += 4) {
    const double x = s0 + i * sup.problem().step_m;
    CHECK(sup.problem().mu_lower[i] == Approx(std::max(0.0, ice.Lower(x, s0, o.risk))).margin(1e-12));
  }
}

TEST_CASE("mixture planner: full_stop caps meet the stop condition at the mixture quantile (bisection)") {
  const fg::FrictionField damp(Class(0.6, 1.0)), ice(Class(0.1, 0.3));
  fc::SupervisorOptions o;
  o.braking_model = fc::BrakingModel::kFullStop;
  o.prior_model = fc::PriorModel::kMixture;
  fc::Supervisor sup(o, damp, fc::MakeSolver("fast"));
  const std::vector<double> w = {0.95, 0.05};
  sup.SetClasses({&damp, &ice}, w);
  const double s0 = 20.0;
  const auto& out = sup.Update({s0, 10.0, 0.0, false}, Cruise());
  REQUIRE(out.mode == fc::ControlMode::kTail);
  const fc::MpcProblem& p = sup.problem();
  const double cap = o.ref_speed_mps + o.max_speed_offset_mps;
  fc::Supervisor stated_sup(
      [&] {
        fc::SupervisorOptions x = o;
        x.prior_model = fc::PriorModel::kStated;
        return x;
      }(),
      damp, fc::MakeSolver("fast"));
  stated_sup.Update({s0, 10.0, 0.0, false}, Cruise());
  for (int i = 1; i <= p.intervals; i += 4) {
    const double from = s0 + i * p.step_m, to = from + 30.0;
    const fg::WorkStats wd = damp.Work(from, to, s0), wi = ice.Work(from, to, s0);
    const std::vector<double> m = {wd.mean_J_per_kg, wi.mean_J_per_kg},
                              sd = {wd.std_J_per_kg, wi.std_J_per_kg};
    const double k = QuantileByBisection(w, m, sd, o.risk, -500.0, 1000.0);
    // The design point's deceleration over the stop's first metres, per class, conditioned on
    // W = K; the largest among the classes that carry >= 1 % of the tail at K.
    const double dq = std::clamp(k / 30.0, 0.0, o.abs_demand_mps2);
    const double rise =
        o.lag_s * std::log((o.abs_demand_mps2 + o.comfort_accel_mps2) / (o.abs_demand_mps2 - dq));
    const double r = std::min(30.0, cap * (o.control_period_s + rise));
    double d = -1.0;
    for (int c = 0; c < 2; ++c) {
      const fg::FrictionField& f = c == 0 ? damp : ice;
      if (w[c] * 0.5 * std::erfc(-(k - m[c]) / (sd[c] * std::sqrt(2.0))) < 0.01 * o.risk) continue;
      const fg::WorkStats a = f.Work(from, from + r, s0), b = f.Work(from + r, to, s0);
      const double cov_ab =
          0.5 * (sd[c] * sd[c] - a.std_J_per_kg * a.std_J_per_kg - b.std_J_per_kg * b.std_J_per_kg);
      const double cond =
          a.mean_J_per_kg + (a.std_J_per_kg * a.std_J_per_kg + cov_ab) / (sd[c] * sd[c]) * (k - m[c]);
      d = std::max(d, std::clamp(cond / r, 0.0, o.abs_demand_mps2));
    }
    REQUIRE(d >= 0.0);
    auto ok = [&](double v) {
      return 0.5 * (v * v - kVf * kVf) +
                 fc::StopLagLoss(v, o.comfort_accel_mps2, d, o.abs_demand_mps2, o.lag_s) +
                 v * o.control_period_s * d <=
             k;
    };
    double lo = 0.0, hi = 100.0;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (ok(mid) ? lo : hi) = mid;
    }
    CHECK(p.max_speed_mps[i] == Approx(std::min(cap, lo)).epsilon(1e-8));
    CHECK(p.max_speed_mps[i] < stated_sup.problem().max_speed_mps[i] - 0.2);  // 5 % ice costs speed
  }
}

namespace {

// S_lead of (28) with m_lead from a mixture, integrated here on the same grid by the
// trapezoid rule, with the mixture's upper quantile by bisection or its mean.
double LeadStopByHand(const std::vector<const fg::FrictionField*>& f, const std::vector<double>& w,
                      bool upper, double risk, double ego, double lead_m, double v_lead, double step) {
  auto mu = [&](double s) {
    std::vector<double> m, sd;
    double mean = 0.0;
    for (std::size_t k = 0; k < f.size(); ++k) {
      m.push_back(f[k]->PosteriorMean(s, ego));
      sd.push_back(f[k]->PosteriorStd(s, ego));
      mean += w[k] * m.back();
    }
    return upper ? QuantileByBisection(w, m, sd, 1.0 - risk, -1.0, 3.0) : mean;
  };
  const double need = 0.5 * (v_lead * v_lead - kVf * kVf);
  double work = 0.0, prev = mu(lead_m);
  for (int k = 1; k < 100000; ++k) {
    const double cur = mu(lead_m + k * step);
    const double dw = 0.5 * 9.81 * (prev + cur) * step;
    if (work + dw >= need) return (k - 1) * step + step * (need - work) / dw;
    work += dw;
    prev = cur;
  }
  return -1.0;
}

}  // namespace

TEST_CASE("mixture planner in ACC: m_lead and the shared-road gap constraint are the mixture's") {
  const fg::FrictionField damp(Class(0.6, 1.0)), ice(Class(0.1, 0.3));
  const std::vector<double> w = {0.8, 0.2};
  fc::StoppingRequirement lead;
  lead.kind = fc::StoppingRequirement::Kind::kLead;
  lead.lead_position_m = 60.0;
  lead.lead_speed_mps = 15.0;
  for (fc::LeadFriction model :
       {fc::LeadFriction::kUpper, fc::LeadFriction::kMean, fc::LeadFriction::kSharedRoad}) {
    INFO("lead model " << static_cast<int>(model));
    fc::SupervisorOptions o;
    o.braking_model = fc::BrakingModel::kAbs;
    o.lead_friction = model;
    o.standstill_gap_m = 2.0;
    o.prior_model = fc::PriorModel::kMixture;
    fc::Supervisor sup(o, damp, fc::MakeSolver("fast"));
    sup.SetClasses({&damp, &ice}, w);
    const auto& out = sup.Update({10.0, 15.0, 0.0, false}, lead);
    const double expect = LeadStopByHand({&damp, &ice}, w, model == fc::LeadFriction::kUpper, o.risk, 10.0,
                                         60.0, 15.0, o.lead_grid_step_m);
    CHECK(out.lead_stopping_m == Approx(expect).epsilon(1e-9));
    fc::SupervisorOptions os = o;
    os.prior_model = fc::PriorModel::kStated;
    fc::Supervisor stated(os, damp, fc::MakeSolver("fast"));
    const auto& st = stated.Update({10.0, 15.0, 0.0, false}, lead);
    if (model == fc::LeadFriction::kUpper) {
      CHECK(out.lead_stopping_m > st.lead_stopping_m);  // the upper quantile is the damp one's at most
    } else {
      CHECK(out.lead_stopping_m > st.lead_stopping_m * 1.15);  // mean friction 0.68 against 0.8
    }
    if (model == fc::LeadFriction::kSharedRoad) {
      REQUIRE(out.tail.active);
      const double stop = 60.0 + out.lead_stopping_m;
      const fg::WorkStats a =
          fc::SharedRoadGapWork(damp, 10.0, out.tail.from_m, out.tail.to_m, stop, 2.0, fg::kNoHold).total;
      const fg::WorkStats b =
          fc::SharedRoadGapWork(ice, 10.0, out.tail.from_m, out.tail.to_m, stop, 2.0, fg::kNoHold).total;
      const double k = QuantileByBisection(w, {a.mean_J_per_kg, b.mean_J_per_kg},
                                           {a.std_J_per_kg, b.std_J_per_kg}, o.risk, -2000.0, 2000.0);
      CHECK(out.tail.terminal_speed_sq_bound == Approx(15.0 * 15.0 + 2.0 * k).epsilon(1e-9));
    }
  }
}
