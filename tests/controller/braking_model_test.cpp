// Braking models of the supervisor (controller::BrakingModel): what each one
// changes against the paper's scheme, checked against independent computations.
#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

#include "controller/supervisor.h"
#include "gp/friction_field.h"
#include "gp/normal.h"

namespace fc = fasp::controller;
namespace fg = fasp::gp;

namespace {

constexpr double kG = 9.81;
constexpr double kVf = 5.0 / 3.6;

fg::FrictionModelOptions MaternDamp() {
  fg::FrictionModelOptions o;
  o.envelope.lower = 0.6;
  o.envelope.upper = 1.0;
  o.length_scale_m = 15.0;
  return o;
}

fc::SupervisorOptions With(fc::BrakingModel m) {
  fc::SupervisorOptions o;
  o.braking_model = m;
  return o;
}

fc::StoppingRequirement Obstacle(double at_m) {
  fc::StoppingRequirement r;
  r.kind = fc::StoppingRequirement::Kind::kObstacle;
  r.obstacle_m = at_m;
  return r;
}

double Quantile(const fg::FrictionField& f, double from, double to, double ego, double risk) {
  const fg::WorkStats w = f.Work(from, to, ego);
  return w.mean_J_per_kg - fg::NormalQuantile(1.0 - risk) * w.std_J_per_kg;
}

}  // namespace

TEST_CASE("abs model: full braking demands the ABS deceleration, the paper's brakes at -g m_lower") {
  const fg::FrictionField field(MaternDamp());
  fc::Supervisor paper(With(fc::BrakingModel::kPaper), field, fc::MakeSolver("fast"));
  fc::Supervisor abs(With(fc::BrakingModel::kAbs), field, fc::MakeSolver("fast"));
  const auto& p = paper.Update({100.0, 10.0, -3.0}, Obstacle(108.0));
  CHECK(p.mode == fc::ControlMode::kFullBraking);
  CHECK(p.command_mps2 == Approx(-kG * field.Lower(100.0, 100.0, 0.10)).epsilon(1e-12));
  const auto& a = abs.Update({100.0, 10.0, -3.0}, Obstacle(108.0));
  CHECK(a.mode == fc::ControlMode::kFullBraking);
  CHECK(a.command_mps2 == -fc::SupervisorOptions{}.abs_demand_mps2);
  CHECK(abs.Update({104.0, 0.9 * kVf, -6.0}, Obstacle(108.0)).command_mps2 == 0.0);
}

TEST_CASE("abs model: ABS activity while braking for a stop latches full braking until V_f") {
  const fg::FrictionField field(MaternDamp());
  fc::Supervisor abs(With(fc::BrakingModel::kAbs), field, fc::MakeSolver("fast"));
  // Far from the obstacle the MPC plans (a solved tail problem, braking).
  const auto& first = abs.Update({40.0, 18.0, -2.0, false}, Obstacle(70.0));
  REQUIRE(first.mode == fc::ControlMode::kTail);
  REQUIRE(first.command_mps2 < 0.0);
  // ABS regulates: the tyres cannot deliver the command; full braking from now on.
  const auto& latched = abs.Update({41.0, 17.8, -5.0, true}, Obstacle(70.0));
  CHECK(latched.mode == fc::ControlMode::kFullBraking);
  CHECK(latched.command_mps2 == -12.0);
  // It stays latched although ABS is quiet again and S*_eff is large...
  CHECK(abs.Update({43.0, 16.0, -8.0, false}, Obstacle(70.0)).mode == fc::ControlMode::kFullBraking);
  // ...until V <= V_f.
  CHECK(abs.Update({60.0, 0.9 * kVf, -8.0, false}, Obstacle(70.0)).command_mps2 == 0.0);
  // The paper's scheme ignores ABS activity.
  fc::Supervisor paper(With(fc::BrakingModel::kPaper), field, fc::MakeSolver("fast"));
  paper.Update({40.0, 18.0, -2.0, false}, Obstacle(70.0));
  CHECK(paper.Update({41.0, 17.8, -5.0, true}, Obstacle(70.0)).mode == fc::ControlMode::kTail);
}

TEST_CASE("abs model: no latch in the cruise phase (constant S*) nor from traction control") {
  const fg::FrictionField field(MaternDamp());
  fc::Supervisor abs(With(fc::BrakingModel::kAbs), field, fc::MakeSolver("fast"));
  fc::StoppingRequirement cruise;
  cruise.kind = fc::StoppingRequirement::Kind::kConstantDistance;
  cruise.distance_m = 30.0;
  abs.Update({10.0, 16.0, 0.0, false}, cruise);
  CHECK(abs.Update({11.0, 16.0, 0.0, true}, cruise).mode == fc::ControlMode::kTail);
  // Driving (command >= 0) with the limiter active is traction control, not ABS.
  fc::Supervisor abs2(With(fc::BrakingModel::kAbs), field, fc::MakeSolver("fast"));
  const auto& drive = abs2.Update({0.0, 5.0, 0.0, false}, Obstacle(200.0));
  REQUIRE(drive.command_mps2 >= 0.0);
  CHECK(abs2.Update({0.5, 5.1, 1.0, true}, Obstacle(200.0)).mode == fc::ControlMode::kTail);
}

TEST_CASE("pointwise_tail: the tail bound is V_f^2 + 2 g ∫ m_lower over the tail (independent quadrature)") {
  const fg::FrictionField field(MaternDamp());
  fc::Supervisor sup(With(fc::BrakingModel::kPointwiseTail), field, fc::MakeSolver("fast"));
  const auto& out = sup.Update({50.0, 15.0, 0.0}, Obstacle(80.0));
  REQUIRE(out.mode == fc::ControlMode::kTail);
  const int n = 20000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += field.Lower(60.0 + (i + 0.5) * 20.0 / n, 50.0, 0.10);
  const double expected = kVf * kVf + 2.0 * kG * sum * 20.0 / n;
  CHECK(out.tail.terminal_speed_sq_bound == Approx(expected).epsilon(1e-6));
  CHECK(sup.problem().terminal_speed_sq_bound == out.tail.terminal_speed_sq_bound);
}

TEST_CASE("whole_stop: node bounds telescope to the horizon's work quantile and the tail gets the rest") {
  const fg::FrictionField field(MaternDamp());
  fc::Supervisor sup(With(fc::BrakingModel::kWholeStop), field, fc::MakeSolver("fast"));
  const auto& out = sup.Update({50.0, 15.0, 0.0}, Obstacle(80.0));
  REQUIRE(out.mode == fc::ControlMode::kTail);
  const auto& p = sup.problem();
  double sum = 0.0;
  for (int i = 0; i < p.intervals; ++i) sum += kG * p.mu_lower[i] * p.step_m;
  CHECK(sum == Approx(Quantile(field, 50.0, 60.0, 50.0, 0.10)).epsilon(1e-9));
  const double tail = Quantile(field, 50.0, 80.0, 50.0, 0.10) - Quantile(field, 50.0, 60.0, 50.0, 0.10);
  CHECK(out.tail.terminal_speed_sq_bound == Approx(kVf * kVf + 2.0 * tail).epsilon(1e-9));
  // Sub-additivity of σ: the whole-stop tail allowance exceeds the paper's tail quantile.
  CHECK(tail > Quantile(field, 60.0, 80.0, 50.0, 0.10));
}

namespace {

// ∫_0^∞ V (d_lim − min(d(t), d_lim))⁺ dt for ḋ = (D − d)/τ, d(0) = d0, by RK4 on a fine grid
// (independent of the closed form in StopLagLoss).
double LagLossByOde(double v, double d0, double limit, double demand, double tau) {
  const double h = tau * 1e-4;
  double d = d0, loss = 0.0;
  auto f = [&](double x) { return (demand - x) / tau; };
  auto gap = [&](double x) { return std::max(0.0, limit - std::min(x, limit)); };
  for (int k = 0; k < 400000 && gap(d) > 0.0; ++k) {
    const double k1 = f(d), k2 = f(d + 0.5 * h * k1), k3 = f(d + 0.5 * h * k2), k4 = f(d + h * k3);
    const double next = d + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    loss += 0.5 * h * (gap(d) + gap(next));  // trapezoid (the kink at d_lim falls inside one step)
    d = next;
  }
  return v * loss;
}

}  // namespace

TEST_CASE("abs_tight: the lag loss equals the integral of the first-order lag (3) to the friction limit") {
  // From cruising (d0 = 0), from a soft brake, from a negative deceleration (accelerating).
  for (double d0 : {0.0, 3.0, 7.5, -1.5}) {
    INFO("d0 = " << d0);
    CHECK(fc::StopLagLoss(28.0, -d0, 8.5, 12.0, 0.15) ==
          Approx(LagLossByOde(28.0, d0, 8.5, 12.0, 0.15)).epsilon(2e-4));
  }
  // Already at the limit: nothing lost.
  CHECK(fc::StopLagLoss(20.0, -9.0, 8.5, 12.0, 0.15) == 0.0);
  // A demand at or below the limit: the deceleration tends to the demand, loss V τ (D − d0).
  CHECK(fc::StopLagLoss(20.0, -2.0, 12.0, 12.0, 0.15) == Approx(20.0 * 0.15 * 10.0).epsilon(1e-12));
  CHECK(fc::StopLagLoss(20.0, -2.0, 12.0, 12.0, 0.15) ==
        Approx(LagLossByOde(20.0, 2.0, 12.0 - 1e-9, 12.0, 0.15)).epsilon(1e-3));
}

TEST_CASE(
    "abs_tight: full braking latches where the stop's chance constraint over the remaining distance is "
    "tight") {
  const fg::FrictionField field(MaternDamp());
  fc::SupervisorOptions o = With(fc::BrakingModel::kAbsTight);
  const double s = 100.0, stop = 150.0, a = -kG * 0.9;  // braking beyond the limit: no lag loss
  const double t = o.control_period_s;
  // The switching speed from the supervisor (bisection on V, a fresh supervisor each time).
  auto latches = [&](double v) {
    fc::Supervisor sup(o, field, fc::MakeSolver("fast"));
    return sup.Update({s, v, a, false}, Obstacle(stop)).mode == fc::ControlMode::kFullBraking;
  };
  double lo = 5.0, hi = 40.0;
  REQUIRE_FALSE(latches(lo));
  REQUIRE(latches(hi));
  for (int k = 0; k < 50; ++k) (latches(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
  // Independently: ½ (V'² − V_f²) = W_q(s', stop) with V' = V + a T and s' = s + V T + ½ a T².
  auto excess = [&](double v) {
    const double vn = v + a * t, moved = v * t + 0.5 * a * t * t;
    return 0.5 * (vn * vn - kVf * kVf) - Quantile(field, s + moved, stop, s, o.risk);
  };
  CHECK(std::abs(excess(hi)) < 0.05);  // J/kg, the bisection's resolution in V
  fc::Supervisor abs(With(fc::BrakingModel::kAbs), field, fc::MakeSolver("fast"));
  // Latched once, it stays until V <= V_f although the constraint is slack again...
  fc::Supervisor tight(o, field, fc::MakeSolver("fast"));
  REQUIRE(tight.Update({s, hi + 0.5, a, false}, Obstacle(stop)).mode == fc::ControlMode::kFullBraking);
  CHECK(tight.tight_latches() == 1);
  const auto& slack = tight.Update({s + 5.0, 10.0, a, false}, Obstacle(stop));
  CHECK(slack.mode == fc::ControlMode::kFullBraking);
  CHECK(slack.command_mps2 == -o.abs_demand_mps2);
  CHECK(tight.Update({s + 20.0, 0.9 * kVf, a, false}, Obstacle(stop)).command_mps2 == 0.0);
  // ...whereas kAbs, at the same slack state, plans.
  CHECK(abs.Update({s + 5.0, 10.0, a, false}, Obstacle(stop)).mode == fc::ControlMode::kTail);
}

TEST_CASE("abs_tight: the lag and the next update move the latch earlier, and cruising never latches") {
  const fg::FrictionField field(MaternDamp());
  fc::SupervisorOptions o = With(fc::BrakingModel::kAbsTight);
  auto switching_speed = [&](double accel, fc::StoppingRequirement req) {
    double lo = 5.0, hi = 40.0;
    for (int k = 0; k < 40; ++k) {
      fc::Supervisor sup(o, field, fc::MakeSolver("fast"));
      const double v = 0.5 * (lo + hi);
      (sup.Update({100.0, v, accel, false}, req).mode == fc::ControlMode::kFullBraking ? hi : lo) = v;
    }
    return hi;
  };
  const double braking = switching_speed(-kG * 0.9, Obstacle(150.0));
  const double coasting = switching_speed(0.0, Obstacle(150.0));
  // From a_v = 0 the brakes need ≈ τ ln(D/(D − d_lim)) to reach the limit and the next
  // update comes a period later: the latch must come at a lower speed.
  CHECK(coasting < braking - 0.3);
  // The cruise phase (constant S*) is no stop: no latch at any speed the MPC can plan.
  fc::StoppingRequirement cruise;
  cruise.kind = fc::StoppingRequirement::Kind::kConstantDistance;
  cruise.distance_m = 50.0;
  fc::Supervisor sup(o, field, fc::MakeSolver("fast"));
  sup.Update({100.0, braking + 0.5, -kG * 0.9, false}, cruise);
  CHECK(sup.tight_latches() == 0);
}

TEST_CASE(
    "abs_full: a required stop before an obstacle is braked fully from its first update, cruising plans") {
  const fg::FrictionField field(MaternDamp());
  fc::SupervisorOptions o = With(fc::BrakingModel::kAbsFull);
  fc::Supervisor full(o, field, fc::MakeSolver("fast"));
  fc::Supervisor abs(With(fc::BrakingModel::kAbs), field, fc::MakeSolver("fast"));
  fc::StoppingRequirement cruise;
  cruise.kind = fc::StoppingRequirement::Kind::kConstantDistance;
  cruise.distance_m = 60.0;
  // Cruise: the same plan as kAbs (the model changes only the stop).
  const auto& c = full.Update({0.0, 15.0, 0.0, false}, cruise);
  const double abs_cruise = abs.Update({0.0, 15.0, 0.0, false}, cruise).command_mps2;
  CHECK(c.mode == fc::ControlMode::kTail);
  CHECK(c.command_mps2 == abs_cruise);
  // The stop: 60 m ahead, far from tight (kAbs plans a gentle stop), kAbsFull brakes fully.
  const auto& gentle = abs.Update({1.5, 15.0, 0.0, false}, Obstacle(61.5));
  CHECK(gentle.mode != fc::ControlMode::kFullBraking);
  CHECK(gentle.command_mps2 > -o.abs_demand_mps2 / 2);
  const auto& f = full.Update({1.5, 15.0, 0.0, false}, Obstacle(61.5));
  CHECK(f.mode == fc::ControlMode::kFullBraking);
  CHECK(f.command_mps2 == -o.abs_demand_mps2);
  // Until V <= V_f, then it releases.
  CHECK(full.Update({30.0, 4.0, -8.0, false}, Obstacle(61.5)).command_mps2 == -o.abs_demand_mps2);
  CHECK(full.Update({40.0, 0.9 * kVf, -8.0, false}, Obstacle(61.5)).command_mps2 == 0.0);
}

namespace {

// The largest V with ½(V² − V_f²) + L_lag(V, a_cmax) + V T d <= W_q(from, to), by bisection on
// the condition itself (the supervisor solves the quadratic in closed form), d the stop's
// first metres' deceleration on the design point W = W_q, here by the conditional mean from
// the joint law of the two windows' works (the covariance from a third window, the union).
double FullStopBisection(const fg::FrictionField& f, const fc::SupervisorOptions& o, double ego, double from,
                         double to, double cap) {
  const double q = Quantile(f, from, to, ego, o.risk);
  const double dq = std::clamp(q / (to - from), 0.0, o.abs_demand_mps2);
  const double rise =
      o.lag_s * std::log((o.abs_demand_mps2 + o.comfort_accel_mps2) / (o.abs_demand_mps2 - dq));
  const double r = std::min(to - from, cap * (o.control_period_s + rise));
  const fg::WorkStats a = f.Work(from, from + r, ego), b = f.Work(from + r, to, ego),
                      w = f.Work(from, to, ego);
  const double cov_ab = 0.5 * (w.std_J_per_kg * w.std_J_per_kg - a.std_J_per_kg * a.std_J_per_kg -
                               b.std_J_per_kg * b.std_J_per_kg);
  const double var_a = a.std_J_per_kg * a.std_J_per_kg;
  const double cond =
      a.mean_J_per_kg + (var_a + cov_ab) / (w.std_J_per_kg * w.std_J_per_kg) * (q - w.mean_J_per_kg);
  const double limit = std::clamp(cond / r, 0.0, o.abs_demand_mps2);
  auto ok = [&](double v) {
    return 0.5 * (v * v - kVf * kVf) +
               fc::StopLagLoss(v, o.comfort_accel_mps2, limit, o.abs_demand_mps2, o.lag_s) +
               v * o.control_period_s * limit <=
           q;
  };
  double lo = 0.0, hi = 100.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

TEST_CASE(
    "full_stop: cruise nodes are capped at the speed the full stop from each node allows, and the plan keeps "
    "it") {
  const fg::FrictionField field(MaternDamp());
  fc::SupervisorOptions o = With(fc::BrakingModel::kFullStop);
  o.ref_speed_mps = 90.0 / 3.6;  // above what a 30 m stop allows on damp at 10 %: the risk limits
  fc::Supervisor sup(o, field, fc::MakeSolver("fast"));
  fc::StoppingRequirement cruise;
  cruise.kind = fc::StoppingRequirement::Kind::kConstantDistance;
  cruise.distance_m = 30.0;
  const double s0 = 20.0;
  const auto& out = sup.Update({s0, 18.0, 0.0, false}, cruise);
  REQUIRE(out.mode == fc::ControlMode::kTail);
  REQUIRE_FALSE(out.fallback);
  const fc::MpcProblem& p = sup.problem();
  const double cap = o.ref_speed_mps + o.max_speed_offset_mps;
  for (int i = 1; i <= p.intervals; ++i) {
    const double from = s0 + i * p.step_m;
    const double expect = std::min(cap, FullStopBisection(field, o, s0, from, from + 30.0, cap));
    CHECK(p.max_speed_mps[i] == Approx(expect).epsilon(1e-9));
    CHECK(expect < o.ref_speed_mps);  // the risk, not V_ref, limits here
    CHECK(sup.plan().speed_mps[i] <= p.max_speed_mps[i] + 1e-6);
  }
  CHECK(p.terminal == fc::TerminalKind::kTailBound);
  CHECK(p.terminal_speed_sq_bound == Approx(p.max_speed_mps[p.intervals] * p.max_speed_mps[p.intervals]));
  // A higher risk allows a higher speed; the paper's tail (abs_tight's plan) allows less.
  fc::SupervisorOptions hi = o;
  hi.risk = 0.30;
  fc::Supervisor sup_hi(hi, field, fc::MakeSolver("fast"));
  sup_hi.Update({s0, 18.0, 0.0, false}, cruise);
  CHECK(sup_hi.problem().max_speed_mps[p.intervals] > p.max_speed_mps[p.intervals]);
  fc::SupervisorOptions tight = o;
  tight.braking_model = fc::BrakingModel::kAbsTight;
  fc::Supervisor paper_plan(tight, field, fc::MakeSolver("fast"));
  const auto& t = paper_plan.Update({s0, 18.0, 0.0, false}, cruise);
  CHECK(t.tail.terminal_speed_bound_mps < std::sqrt(out.tail.terminal_speed_sq_bound));
}

TEST_CASE("full_stop: the stop is braked fully from its first update, a lead is followed as abs") {
  const fg::FrictionField field(MaternDamp());
  fc::SupervisorOptions o = With(fc::BrakingModel::kFullStop);
  fc::Supervisor full(o, field, fc::MakeSolver("fast"));
  const auto& f = full.Update({1.5, 15.0, 0.0, false}, Obstacle(61.5));
  CHECK(f.mode == fc::ControlMode::kFullBraking);
  CHECK(f.command_mps2 == -o.abs_demand_mps2);
  CHECK(full.Update({40.0, 0.9 * kVf, -8.0, false}, Obstacle(61.5)).command_mps2 == 0.0);
  fc::StoppingRequirement lead;
  lead.kind = fc::StoppingRequirement::Kind::kLead;
  lead.lead_position_m = 60.0;
  lead.lead_speed_mps = 15.0;
  fc::Supervisor abs(With(fc::BrakingModel::kAbs), field, fc::MakeSolver("fast"));
  fc::Supervisor full2(o, field, fc::MakeSolver("fast"));
  const auto& a = abs.Update({10.0, 15.0, 0.0, false}, lead);
  const double abs_cmd = a.command_mps2;
  const double abs_max = abs.problem().max_speed_mps.back();
  const auto& g = full2.Update({10.0, 15.0, 0.0, false}, lead);
  CHECK(g.command_mps2 == abs_cmd);
  CHECK(full2.problem().max_speed_mps.back() == abs_max);
}
