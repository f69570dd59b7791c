// The shared-road gap functional (S1)-(S2) of controller/shared_road.h: its moments against a
// dense quadrature of the posterior and against GP draws, the idealised two-car stop against
// a direct time simulation of two friction-limited point masses on sampled roads, and the
// terminal bound the supervisor hands the MPC.
#include "controller/shared_road.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <catch2/catch.hpp>

#include "controller/rss_baseline.h"
#include "controller/solver_factory.h"
#include "controller/stopping_distance.h"
#include "controller/supervisor.h"
#include "controller/tail_constraint.h"
#include "gp/friction_field.h"
#include "gp/friction_sampler.h"
#include "gp/normal.h"

namespace fc = fasp::controller;
namespace fg = fasp::gp;

namespace {
constexpr double kG = 9.81;

// Snow (0.3–0.5) turning ice (0.1–0.3) at step_m, Matérn ℓ = 15 m.
fg::FrictionModelOptions SnowIce(double step_m) {
  fg::FrictionModelOptions o;
  o.envelope.lower = 0.3;
  o.envelope.upper = 0.5;
  o.envelope.steps.push_back({step_m, 5.0, 0.1, 0.3});
  o.length_scale_m = 15.0;
  return o;
}

// Simpson weights on n + 1 equally spaced nodes (n even) times the step.
std::vector<double> SimpsonWeights(int n, double h) {
  std::vector<double> w(static_cast<std::size_t>(n + 1));
  for (int k = 0; k <= n; ++k) w[k] = (k == 0 || k == n ? 1.0 : (k % 2 ? 4.0 : 2.0)) * h / 3.0;
  return w;
}

struct Nodes {
  std::vector<double> x, w;  // w carries the sign of the interval (a > b: negative)
};
Nodes Grid(double a, double b, int n) {
  Nodes g;
  const double h = (b - a) / n;
  g.w = SimpsonWeights(n, h);
  for (int k = 0; k <= n; ++k) g.x.push_back(a + k * h);
  return g;
}

// g ∫_a^b of the piecewise-linear truth (exact trapezoids between its nodes).
double TrueWork(const fg::FrictionProfile& p, double a, double b) {
  if (b < a) return -TrueWork(p, b, a);
  const int n = std::max(1, static_cast<int>(std::ceil((b - a) / (0.25 * p.step_m))));
  const double h = (b - a) / n;
  double sum = 0.0;
  for (int k = 0; k < n; ++k) sum += 0.5 * (p.At(a + k * h) + p.At(a + (k + 1) * h)) * h;
  return kG * sum;
}

// A friction-limited point mass, V̇ = −g μ(x) while V > 0, integrated in time with RK4.
struct PointMass {
  double x, v;
  bool stopped = false;
  void Step(const fg::FrictionProfile& mu, double dt) {
    if (stopped) return;
    auto a = [&](double s) { return -kG * std::max(0.0, mu.At(s)); };
    const double k1x = v, k1v = a(x);
    const double k2x = v + 0.5 * dt * k1v, k2v = a(x + 0.5 * dt * k1x);
    const double k3x = v + 0.5 * dt * k2v, k3v = a(x + 0.5 * dt * k2x);
    const double k4x = v + dt * k3v, k4v = a(x + dt * k3x);
    const double vn = v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (vn <= 0.0) {
      // Stop inside the step: the distance left at the present deceleration, v² / (2 g μ(x)).
      x += v * v / (2.0 * std::max(1e-9, -a(x)));
      v = 0.0;
      stopped = true;
      return;
    }
    x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    v = vn;
  }
};

struct TwoCarOutcome {
  double min_gap_m, final_gap_m, lead_stop_m;
};
TwoCarOutcome SimulateTwoCars(const fg::FrictionProfile& mu, double ego_m, double ego_v, double lead_m,
                              double lead_v) {
  PointMass ego{ego_m, ego_v}, lead{lead_m, lead_v};
  double min_gap = lead_m - ego_m;
  const double dt = 5e-4;
  for (int k = 0; k < 200000 && !(ego.stopped && lead.stopped); ++k) {
    lead.Step(mu, dt);
    ego.Step(mu, dt);
    min_gap = std::min(min_gap, lead.x - ego.x);
  }
  return {min_gap, lead.x - ego.x, lead.x};
}

}  // namespace

TEST_CASE("gap functional: mean and std equal a dense quadrature of the posterior") {
  fg::FrictionModelOptions o = SnowIce(60.0);
  o.camera.view_distance_m = 80.0;
  o.camera.confidence_at_view = 0.7;
  o.observations = {{5.0, 0.42, 0.02}, {22.0, 0.36, 0.03}, {47.0, 0.33, 0.02}};
  const fg::FrictionField field(o);
  const double ego = 0.0;
  struct Case {
    double from, lead, stop, window, hold;
  };
  const Case cases[] = {
      {10.0, 35.0, 71.0, 2.0, fg::kNoHold},  // gap ahead of the horizon, window across the step
      {10.0, 35.0, 71.0, 0.0, fg::kNoHold},  // Δd_min = 0: the gap alone
      {30.0, 24.0, 50.0, 2.0, fg::kNoHold},  // negative gap: the horizon ends past the lead
      {10.0, 35.0, 36.5, 2.0, fg::kNoHold},  // window reaching back over the gap's end
      {10.0, 35.0, 71.0, 3.0, 35.0},         // occlusion: held beyond the lead
  };
  for (const Case& c : cases) {
    INFO("from " << c.from << " lead " << c.lead << " stop " << c.stop << " window " << c.window << " hold "
                 << c.hold);
    const fc::GapFunctional f = fc::SharedRoadGapWork(field, ego, c.from, c.lead, c.stop, c.window, c.hold);
    // F = Σ_j w_j μ(x_j) over both intervals, the window with a minus sign.
    Nodes all = Grid(c.from, c.lead, 400);
    if (c.window > 0.0) {
      Nodes win = Grid(c.stop - c.window, c.stop, 40);
      for (std::size_t j = 0; j < win.x.size(); ++j) {
        all.x.push_back(win.x[j]);
        all.w.push_back(-win.w[j]);
      }
    }
    double mean = 0.0, var = 0.0;
    for (std::size_t i = 0; i < all.x.size(); ++i) {
      mean += all.w[i] * field.PosteriorMean(all.x[i], ego, c.hold);
      for (std::size_t j = 0; j < all.x.size(); ++j)
        var += all.w[i] * all.w[j] * field.PosteriorCovariance(all.x[i], all.x[j], ego, c.hold);
    }
    mean *= kG;
    var *= kG * kG;
    CHECK(f.total.mean_J_per_kg == Approx(mean).epsilon(1e-6));
    CHECK(f.total.std_J_per_kg == Approx(std::sqrt(var)).epsilon(2e-3));
    CHECK(f.total.mean_J_per_kg == Approx(f.gap.mean_J_per_kg - f.window.mean_J_per_kg));
  }
}

TEST_CASE("gap functional: mean and variance match Monte Carlo over draws of the road") {
  // Camera 100 %, no observations: the planner's posterior is the distribution the truth is
  // drawn from, so F of the sampled roads must have the functional's moments.
  const fg::FrictionModelOptions o = SnowIce(60.0);
  const fg::FrictionField field(o);
  const double from = 10.0, lead = 32.0, stop = 74.0, window = 2.0;
  const fc::GapFunctional f = fc::SharedRoadGapWork(field, 0.0, from, lead, stop, window, fg::kNoHold);
  const int n = 4000;
  double sum = 0.0, sum_sq = 0.0;
  for (int k = 0; k < n; ++k) {
    const fg::FrictionProfile truth = fg::SampleTrueFriction(o, -5.0, 100.0, 0.25, 1000 + k);
    const double x = TrueWork(truth, from, lead) - TrueWork(truth, stop - window, stop);
    sum += x;
    sum_sq += x * x;
  }
  const double mean = sum / n;
  const double var = (sum_sq - n * mean * mean) / (n - 1);
  const double sd = f.total.std_J_per_kg;
  CHECK(std::abs(mean - f.total.mean_J_per_kg) < 4.0 * sd / std::sqrt(n));
  // The sample variance of a normal has standard error σ² √(2 / (n − 1)).
  CHECK(std::abs(var - sd * sd) < 4.0 * sd * sd * std::sqrt(2.0 / (n - 1)));
  // The window and the gap are ~40 m apart (ℓ = 15 m): nearly independent, but not quite.
  CHECK(f.covariance_J2_per_kg2 > 0.0);
  CHECK(f.covariance_J2_per_kg2 < 0.05 * f.gap.std_J_per_kg * f.window.std_J_per_kg);
}

TEST_CASE("two friction-limited point masses on sampled roads: the gap inequality decides the stop order") {
  // Ego 20 m behind the lead and faster, both braking at the friction limit from now on a
  // snow road turning ice under the lead's stop; the speeds put about half of the roads on
  // either side of the inequality.
  const fg::FrictionModelOptions o = SnowIce(115.0);
  const double ego_m = 80.0, lead_m = 100.0, ego_v = 19.3, lead_v = 15.0;
  for (double gap_min : {0.0, 2.0}) {
    INFO("standstill gap " << gap_min);
    int agree = 0, hits = 0, transient = 0, n = 1000;
    double worst_disagreement = 0.0;
    for (int k = 0; k < n; ++k) {
      const fg::FrictionProfile mu = fg::SampleTrueFriction(o, 0.0, 400.0, 0.25, 77 + k);
      const TwoCarOutcome out = SimulateTwoCars(mu, ego_m, ego_v, lead_m, lead_v);
      // (S1): g ∫_{s_E}^{s_L} μ >= ½ V_E² − ½ V_L² + g ∫_{x_L − Δd}^{x_L} μ.
      const double lhs = TrueWork(mu, ego_m, lead_m);
      const double rhs =
          0.5 * (ego_v * ego_v - lead_v * lead_v) + TrueWork(mu, out.lead_stop_m - gap_min, out.lead_stop_m);
      const bool predicted_safe = lhs >= rhs;
      const bool stopped_behind = out.final_gap_m >= gap_min;
      if (predicted_safe == stopped_behind) {
        ++agree;
      } else {
        worst_disagreement = std::max(worst_disagreement, std::abs(lhs - rhs));
      }
      hits += out.min_gap_m < gap_min;
      // A hit before standstill although the ego stops far enough behind.
      transient += out.min_gap_m < gap_min && stopped_behind;
    }
    CHECK(hits > n / 5);
    CHECK(hits < 4 * n / 5);
    // Exact in continuous time; a disagreement can only be a road within the integration
    // error (~1e-3 J/kg) of the boundary.
    CHECK(agree >= n - 1);
    CHECK(worst_disagreement < 1e-2);
    // With the ego 20 m behind, no gap closes below Δd_min before standstill (the ego reaches
    // every position well after the lead, see docs/acc_shared_road.md).
    CHECK(transient == 0);
  }
}

TEST_CASE("with Δd_min > 0 the minimum gap can come before standstill when the ego starts close") {
  // The documented exception of the standstill inequality: ice (0.1) with a dry patch (1.0)
  // under the lead's path. The ego starts 0.5 m beyond Δd_min behind the lead at the speed
  // that makes the standstill inequality hold with 1 J/kg to spare: on ice it follows the
  // lead's speed profile Δd_min behind, on the patch the window friction is higher than the
  // last window's, the ego is faster than the lead Δd_min ahead and closes the gap.
  fg::FrictionProfile mu;
  mu.start_m = 0.0;
  mu.step_m = 0.25;
  for (double s = 0.0; s <= 300.0; s += mu.step_m) mu.mu.push_back(s >= 104.0 && s < 110.0 ? 1.0 : 0.1);
  const double gap_min = 2.0, lead_m = 100.0, lead_v = 12.0, ego_m = lead_m - gap_min - 0.5;
  // Stop point of the lead (integrate the deceleration), then the speed V_E that leaves 1 J/kg.
  const TwoCarOutcome probe = SimulateTwoCars(mu, ego_m, 0.0, lead_m, lead_v);
  const double window = TrueWork(mu, probe.lead_stop_m - gap_min, probe.lead_stop_m);
  const double ego_v = std::sqrt(2.0 * (TrueWork(mu, ego_m, lead_m) - window - 1.0) + lead_v * lead_v);
  const TwoCarOutcome out = SimulateTwoCars(mu, ego_m, ego_v, lead_m, lead_v);
  CHECK(out.final_gap_m >= gap_min);  // the standstill inequality holds ...
  CHECK(out.min_gap_m < gap_min);     // ... and still the gap closed below Δd_min on the way
  // The sufficient form with the largest window on the lead's path says "unsafe".
  double max_window = 0.0;
  for (double y = lead_m; y + gap_min <= out.lead_stop_m; y += 0.25)
    max_window = std::max(max_window, TrueWork(mu, y, y + gap_min));
  CHECK(TrueWork(mu, ego_m, lead_m) < 0.5 * (ego_v * ego_v - lead_v * lead_v) + max_window);
}

TEST_CASE("shared_road: the supervisor's tail bound is V_L² + 2 (m_F − z σ_F) over [s + S, s_L]") {
  const fg::FrictionField field(SnowIce(120.0));
  fc::SupervisorOptions o;
  o.lead_friction = fc::LeadFriction::kSharedRoad;
  o.standstill_gap_m = 2.0;
  o.risk = 0.05;
  fc::Supervisor sup(o, field, fc::MakeSolver(fc::SolverBackend::kFast));
  fc::StoppingRequirement req;
  req.kind = fc::StoppingRequirement::Kind::kLead;
  req.lead_position_m = 60.0;
  req.lead_speed_mps = 15.0;
  const fc::EgoState ego{30.0, 16.0, 0.0, false};
  const fc::ControlOutput& out = sup.Update(ego, req);
  REQUIRE(out.mode == fc::ControlMode::kTail);
  // The lead's predicted stop (28) with the posterior mean.
  fc::SupervisorOptions mean = o;
  mean.lead_friction = fc::LeadFriction::kMean;
  const double stop = 60.0 + fc::LeadStoppingDistance(mean, field, 30.0, 60.0, 15.0, fg::kNoHold);
  CHECK(out.lead_stopping_m == Approx(stop - 60.0).epsilon(1e-12));
  const fc::GapFunctional f = fc::SharedRoadGapWork(field, 30.0, 40.0, 60.0, stop, 2.0, fg::kNoHold);
  const double z = fg::NormalQuantile(0.95);
  CHECK(out.tail.from_m == 40.0);
  CHECK(out.tail.to_m == 60.0);
  CHECK(out.tail.terminal_speed_sq_bound ==
        Approx(15.0 * 15.0 + 2.0 * (f.total.mean_J_per_kg - z * f.total.std_J_per_kg)).epsilon(1e-12));
  CHECK(sup.problem().terminal_speed_sq_bound == out.tail.terminal_speed_sq_bound);
  // The actuator buffer (30) moves the lead's end of the gap back by V τ_av.
  o.actuator_buffer = true;
  fc::Supervisor buffered(o, field, fc::MakeSolver(fc::SolverBackend::kFast));
  const fc::ControlOutput& b = buffered.Update(ego, req);
  CHECK(b.tail.to_m == Approx(60.0 - 16.0 * o.lag_s));
  CHECK(b.tail.terminal_speed_sq_bound < out.tail.terminal_speed_sq_bound);
}

TEST_CASE("shared_road does not depend on the friction under the lead's braking") {
  // Two roads equal up to the lead and different beyond it: upper's bound changes, the
  // shared-road bound only through the Δd_min window (here 0: not at all).
  fg::FrictionModelOptions a = SnowIce(1000.0);
  fg::FrictionModelOptions b = SnowIce(1000.0);
  b.envelope.steps = {{60.0, 0.25, 0.1, 0.3}};  // ice 10 m beyond the lead, a sharp step
  for (auto lf : {fc::LeadFriction::kUpper, fc::LeadFriction::kSharedRoad}) {
    fc::SupervisorOptions o;
    o.lead_friction = lf;
    o.standstill_gap_m = 0.0;
    const fg::FrictionField fa(a), fb(b);
    fc::Supervisor sa(o, fa, fc::MakeSolver(fc::SolverBackend::kFast)),
        sb(o, fb, fc::MakeSolver(fc::SolverBackend::kFast));
    fc::StoppingRequirement req;
    req.kind = fc::StoppingRequirement::Kind::kLead;
    req.lead_position_m = 50.0;
    req.lead_speed_mps = 15.0;
    const fc::EgoState ego{20.0, 16.0, 0.0, false};
    const double ba = sa.Update(ego, req).tail.terminal_speed_sq_bound;
    const double bb = sb.Update(ego, req).tail.terminal_speed_sq_bound;
    if (lf == fc::LeadFriction::kUpper) {
      CHECK(std::abs(bb - ba) > 1.0);  // the lead stops later on the ice: more room
    } else {
      CHECK(bb == Approx(ba).epsilon(1e-9));
    }
  }
}

TEST_CASE("shared_road RSS baseline: (41) with one friction, the gap's mean lower bound, for both cars") {
  // Spatially uniform 0.3 / 0.5: m_lower is known in closed form everywhere.
  fg::FrictionModelOptions ro;
  ro.envelope.lower = 0.3;
  ro.envelope.upper = 0.5;
  ro.spatially_uniform = true;
  const fg::FrictionField field(ro);
  fc::SupervisorOptions o;
  o.risk = 0.10;
  o.lag_s = 0.2;
  o.actuator_buffer = true;
  o.standstill_gap_m = 2.0;
  o.lead_friction = fc::LeadFriction::kSharedRoad;
  const double lower = 0.4 - fg::NormalQuantile(0.9) * 0.1 / fg::NormalQuantile(0.975);
  const fc::RssInputs in{100.0, 70.0 / 3.6, 130.0, 50.0 / 3.6};
  const double v = in.ego_speed_mps, vl = in.lead_speed_mps;
  for (auto window : {fc::RssWindow::kToLead, fc::RssWindow::kToStop}) {
    fc::RssReading reading;
    reading.window = window;
    const auto out = fc::RssBaselineCommand(o, 15.0, 0.2, field, in, reading);
    CHECK(out.window_end_m == 130.0);  // the gap, whatever the reading
    CHECK(out.mean_lower_bound == Approx(lower).epsilon(1e-12));
    CHECK(out.lead_friction == out.mean_lower_bound);
    CHECK(out.min_distance_m == Approx((v * v - vl * vl) / (2 * kG * lower) + v * 0.2 + 2.0).epsilon(1e-12));
  }
  // A slower ego: the speed term turns negative, Δs_min falls below V τ_av + Δd_min.
  const auto slow =
      fc::RssBaselineCommand(o, 15.0, 0.2, field, fc::RssInputs{100.0, 40.0 / 3.6, 130.0, 50.0 / 3.6});
  CHECK(slow.min_distance_m < 40.0 / 3.6 * 0.2 + 2.0);
}
