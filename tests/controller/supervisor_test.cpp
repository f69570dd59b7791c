// Supervisor (§VII-D-2) with the GP friction field: tail bound (32) against the
// uniform-friction closed form, mode switching (tail / in-horizon stop / full braking),
// fallback on solver failure, occlusion and warm starts; run for every backend.
#include "controller/supervisor.h"

#include <cmath>
#include <memory>
#include <vector>

#include <catch2/catch.hpp>

#include "backends.h"
#include "controller/fast_solver.h"
#include "controller/tail_constraint.h"
#include "gp/friction_field.h"
#include "gp/normal.h"
#include "mpc_test_util.h"

namespace fc = fasp::controller;
namespace fg = fasp::gp;

namespace {

constexpr double kG = 9.81;
constexpr double kVf = 5.0 / 3.6;

// §IX damp road, spatially uniform friction: mean 0.8, envelopes 0.6 / 1.0.
fg::FrictionModelOptions UniformRoad() {
  fg::FrictionModelOptions o;
  o.envelope.lower = 0.6;
  o.envelope.upper = 1.0;
  o.spatially_uniform = true;
  return o;
}

// Snow → ice (§X): mean 0.4 → 0.2, ±0.1, step at 150 m.
fg::FrictionModelOptions SnowToIce() {
  fg::FrictionModelOptions o;
  o.envelope.lower = 0.3;
  o.envelope.upper = 0.5;
  o.envelope.steps.push_back(fg::EnvelopeStep{150.0, 5.0, 0.1, 0.3});
  return o;
}

std::string_view Backend() {
  return GENERATE(from_range(std::begin(fc::testing::kBackends), std::end(fc::testing::kBackends)));
}

fc::StoppingRequirement Constant(double distance_m) {
  fc::StoppingRequirement r;
  r.kind = fc::StoppingRequirement::Kind::kConstantDistance;
  r.distance_m = distance_m;
  return r;
}

}  // namespace

TEST_CASE("supervisor: default options are valid and bad ones are named") {
  fc::SupervisorOptions o;
  CHECK_NOTHROW(o.Validate());
  o.risk = 1.5;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("risk"));
  o = fc::SupervisorOptions{};
  o.min_speed_mps = 2.0;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("min_speed_mps"));
}

TEST_CASE("supervisor: uniform friction, S* = 30 m, terminal speed equals the analytic bound") {
  const auto name = Backend();
  INFO("backend " << name);
  const fg::FrictionField field(UniformRoad());
  const double a0 = 0.2 / fg::NormalQuantile(0.975);
  for (double risk : {0.01, 0.10, 0.50}) {
    fc::SupervisorOptions o;
    o.risk = risk;
    fc::Supervisor sup(o, field, fc::MakeSolver(name));
    const auto& out = sup.Update({100.0, 60.0 / 3.6, 0.0}, Constant(30.0));
    REQUIRE(out.solved);
    REQUIRE(out.status == fc::SolveStatus::kSuccess);
    CHECK_FALSE(out.fallback);
    CHECK(out.mode == fc::ControlMode::kTail);
    CHECK(out.available_distance_m == Approx(30.0));
    REQUIRE(out.tail.active);
    CHECK(out.tail.from_m == Approx(110.0));
    CHECK(out.tail.to_m == Approx(130.0));
    const double z = fg::NormalQuantile(1.0 - risk);
    CHECK(out.tail.work.mean_J_per_kg == Approx(kG * 20.0 * 0.8).epsilon(1e-6));
    CHECK(out.tail.work.std_J_per_kg == Approx(kG * 20.0 * a0).epsilon(1e-6));
    const double analytic = std::sqrt(kVf * kVf + 2.0 * kG * 20.0 * (0.8 - z * a0));
    CHECK(out.tail.terminal_speed_bound_mps == Approx(analytic).epsilon(1e-9));
    fc::testing::CheckPlan(sup.problem(), sup.plan());
    for (double mu : sup.problem().mu_lower) CHECK(mu == Approx(0.8 - z * a0).epsilon(1e-9));
    INFO("risk " << risk);
    if (analytic < 60.0 / 3.6) {  // the bound binds: V_ref is well above it
      CHECK(std::abs(sup.plan().speed_mps.back() - analytic) <= 1e-4);
    }
    CHECK(out.command_mps2 == sup.plan().command_mps2[0]);
  }
}

TEST_CASE("supervisor: in-horizon stop engages when S*_eff <= S, at the nearest node") {
  const auto name = Backend();
  const fg::FrictionField field(UniformRoad());
  fc::SupervisorOptions o;
  o.full_braking_below_m = 5.0;
  fc::Supervisor sup(o, field, fc::MakeSolver(name));
  const auto& out = sup.Update({0.0, 6.0, 0.0}, Constant(7.1));
  CHECK(out.mode == fc::ControlMode::kInHorizonStop);
  CHECK_FALSE(out.tail.active);
  REQUIRE(out.status == fc::SolveStatus::kSuccess);
  CHECK(out.stop_node == 14);  // ρ* = 7.1 m → node 14 (7.0 m)
  CHECK(sup.problem().terminal == fc::TerminalKind::kInHorizonStop);
  CHECK(sup.plan().speed_mps[14] <= kVf + 1e-6);
  fc::testing::CheckPlan(sup.problem(), sup.plan());
  // Exactly S*_eff = S with the paper's 10 m threshold: in-horizon stop at node N.
  fc::Supervisor sup2(fc::SupervisorOptions{}, field, fc::MakeSolver(name));
  const auto& out2 = sup2.Update({0.0, 6.0, 0.0}, Constant(10.0));
  CHECK(out2.mode == fc::ControlMode::kInHorizonStop);
  CHECK(out2.stop_node == 20);
}

TEST_CASE("supervisor: full braking u = -g m_lower when S*_eff < 10 m, then holds V_f") {
  const auto name = Backend();
  const fg::FrictionField field(UniformRoad());
  fc::Supervisor sup(fc::SupervisorOptions{}, field, fc::MakeSolver(name));
  fc::StoppingRequirement obstacle;
  obstacle.kind = fc::StoppingRequirement::Kind::kObstacle;
  obstacle.obstacle_m = 109.0;
  const auto& out = sup.Update({100.0, 10.0, -3.0}, obstacle);
  CHECK(out.mode == fc::ControlMode::kFullBraking);
  CHECK_FALSE(out.solved);
  CHECK_FALSE(out.fallback);
  CHECK(out.available_distance_m == Approx(9.0));
  const double m_lower = field.Lower(100.0, 100.0, 0.10);
  CHECK(out.command_mps2 == Approx(-kG * m_lower).epsilon(1e-12));
  const auto& slow = sup.Update({105.0, kVf * 0.9, -3.0}, obstacle);
  CHECK(slow.mode == fc::ControlMode::kFullBraking);
  CHECK(slow.command_mps2 == 0.0);
  CHECK(sup.solver_failures() == 0);
}

TEST_CASE("supervisor: an infeasible problem returns a failure status and falls back") {
  const auto name = Backend();
  const fg::FrictionField field(UniformRoad());
  // 25 m/s with 12 m available: V_N <= ~5.3 m/s within 10 m is impossible.
  const fc::EgoState ego{0.0, 25.0, 0.0};
  SECTION("handed to the solver") {
    fc::SupervisorOptions o;
    o.skip_certainly_infeasible = false;
    fc::Supervisor sup(o, field, fc::MakeSolver(name));
    const auto& out = sup.Update(ego, Constant(12.0));
    CHECK(out.solved);
    CHECK_FALSE(out.skipped_infeasible);
    CHECK(out.status != fc::SolveStatus::kSuccess);
    CHECK(out.fallback);
    CHECK(sup.solver_failures() == 1);
    CHECK(out.command_mps2 == Approx(-kG * sup.problem().mu_lower[0]));
    // The next feasible update solves again.
    const auto& ok = sup.Update({0.5, 16.0, 0.0}, Constant(30.0));
    CHECK(ok.status == fc::SolveStatus::kSuccess);
    CHECK_FALSE(ok.fallback);
    CHECK(sup.solver_failures() == 1);
  }
  SECTION("recognised by the full-braking rollout without a solve") {
    fc::Supervisor sup(fc::SupervisorOptions{}, field, fc::MakeSolver(name));
    const auto& out = sup.Update(ego, Constant(12.0));
    CHECK_FALSE(out.solved);
    CHECK(out.skipped_infeasible);
    CHECK(out.fallback);
    CHECK(out.status == fc::SolveStatus::kInfeasible);
    CHECK(sup.infeasible_skips() == 1);
    CHECK(sup.solver_failures() == 0);
    CHECK(out.command_mps2 == Approx(-kG * sup.problem().mu_lower[0]));
  }
  SECTION("a barely feasible problem is not skipped") {
    // 16.3 m/s against the 16.26 m/s bound of the §IX cruise: reachable, must be solved.
    fc::Supervisor sup(fc::SupervisorOptions{}, field, fc::MakeSolver(name));
    const auto& out = sup.Update({0.0, 16.3, 0.0}, Constant(30.0));
    CHECK(out.solved);
    CHECK_FALSE(out.skipped_infeasible);
    CHECK(out.status == fc::SolveStatus::kSuccess);
  }
}

TEST_CASE("supervisor: the skip test never rejects a problem the solver can solve") {
  // Sweep speeds around the feasibility edge at S* = 14 m: whenever the supervisor skips,
  // the solver (called directly on the same problem) must fail as well.
  // Also on the snow → ice step inside the horizon, where (40d) limits |a_v| to a_cmax.
  const auto name = Backend();
  fc::SupervisorOptions skip_off;
  skip_off.skip_certainly_infeasible = false;
  for (int road = 0; road < 2; ++road) {
    const fg::FrictionField field(road == 0 ? UniformRoad() : SnowToIce());
    const double ego_m = road == 0 ? 0.0 : 143.0;
    int skipped = 0, solved_count = 0;
    for (double v = 6.0; v <= 16.0; v += 0.5) {
      fc::Supervisor with(fc::SupervisorOptions{}, field, fc::MakeSolver(name));
      fc::Supervisor without(skip_off, field, fc::MakeSolver(name));
      const bool skip = with.Update({ego_m, v, -2.0}, Constant(14.0)).skipped_infeasible;
      const auto& direct = without.Update({ego_m, v, -2.0}, Constant(14.0));
      INFO("road " << road << " speed " << v);
      if (skip) {
        ++skipped;
        CHECK(direct.status != fc::SolveStatus::kSuccess);
      }
      if (direct.status == fc::SolveStatus::kSuccess) ++solved_count;
    }
    CHECK(skipped > 0);
    CHECK(solved_count > 0);
  }
}

TEST_CASE("supervisor: a negative tail bound (below V_min^2) still calls the solver, which fails") {
  const auto name = Backend();
  // Large uncertainty, tiny risk: m_W − z σ_W < 0 over a short tail.
  fg::FrictionModelOptions road;
  road.envelope.lower = 0.05;
  road.envelope.upper = 0.95;
  road.spatially_uniform = true;
  const fg::FrictionField field(road);
  fc::SupervisorOptions o;
  o.risk = 0.001;
  fc::Supervisor sup(o, field, fc::MakeSolver(name));
  const auto& out = sup.Update({0.0, 5.0, 0.0}, Constant(12.0));
  REQUIRE(out.tail.active);
  CHECK(out.tail.terminal_speed_sq_bound < o.min_speed_mps * o.min_speed_mps);
  CHECK(std::isnan(out.tail.terminal_speed_bound_mps));
  CHECK(out.solved);
  CHECK(out.fallback);
  CHECK(out.status != fc::SolveStatus::kSuccess);
  CHECK(sup.solver_failures() == 1);
}

TEST_CASE("supervisor: x_init's acceleration is clamped to what (40d) can admit") {
  const auto name = Backend();
  const fg::FrictionField field(UniformRoad());
  fc::Supervisor sup(fc::SupervisorOptions{}, field, fc::MakeSolver(name));
  const auto& out = sup.Update({0.0, 16.0, -12.0}, Constant(30.0));
  CHECK(sup.problem().initial_accel_mps2 == Approx(-kG * sup.problem().mu_lower[0]));
  CHECK(out.status == fc::SolveStatus::kSuccess);
}

TEST_CASE("supervisor: occlusion holds friction beyond the lead for the tail and m_lower") {
  const auto name = Backend();
  const fg::FrictionField field(SnowToIce());
  fc::StoppingRequirement lead;
  lead.kind = fc::StoppingRequirement::Kind::kLead;
  lead.lead_position_m = 140.0;
  lead.lead_speed_mps = 60.0 / 3.6;
  const fc::EgoState ego{120.0, 60.0 / 3.6, 0.0};
  fc::SupervisorOptions o;
  o.ref_speed_mps = 60.0 / 3.6;
  fc::SupervisorOptions occluded = o;
  occluded.occlusion = true;
  fc::Supervisor open(o, field, fc::MakeSolver(name));
  fc::Supervisor hidden(occluded, field, fc::MakeSolver(name));
  const fc::ControlOutput a = open.Update(ego, lead);
  const fc::ControlOutput b = hidden.Update(ego, lead);
  REQUIRE(a.tail.active);
  REQUIRE(b.tail.active);
  // The held friction at 140 m (snow) is higher than the ice beyond 150 m, so the lead
  // stops sooner under occlusion with `upper`, and the ego's tail gets more work.
  CHECK(b.lead_stopping_m < a.lead_stopping_m);
  const double mu_lead = field.Upper(140.0, 120.0, 0.10, 140.0);
  CHECK(b.lead_stopping_m ==
        Approx((lead.lead_speed_mps * lead.lead_speed_mps - kVf * kVf) / (2 * kG * mu_lead)).epsilon(1e-9));
  const auto wb = field.Work(b.tail.from_m, b.tail.to_m, 120.0, 140.0);
  CHECK(b.tail.work.mean_J_per_kg == Approx(wb.mean_J_per_kg).epsilon(1e-12));
  CHECK(b.tail.work.std_J_per_kg == Approx(wb.std_J_per_kg).epsilon(1e-12));
  const auto wa = field.Work(a.tail.from_m, a.tail.to_m, 120.0, fg::kNoHold);
  CHECK(a.tail.work.mean_J_per_kg == Approx(wa.mean_J_per_kg).epsilon(1e-12));
  CHECK(b.tail.to_m < a.tail.to_m);
}

TEST_CASE("supervisor: warm-started closed loop keeps solving and Reset forgets the plan") {
  const auto name = Backend();
  const fg::FrictionField field(UniformRoad());
  fc::Supervisor sup(fc::SupervisorOptions{}, field, fc::MakeSolver(name));
  double s = 0.0, v = 60.0 / 3.6;
  for (int k = 0; k < 20; ++k) {
    const auto& out = sup.Update({s, v, 0.0}, Constant(30.0));
    REQUIRE(out.status == fc::SolveStatus::kSuccess);
    s += v * 0.05;
  }
  sup.Reset();
  CHECK(sup.Update({s, v, 0.0}, Constant(30.0)).status == fc::SolveStatus::kSuccess);
  CHECK(sup.solver_failures() == 0);
}

namespace {

// Passes every solve to the fast backend and keeps a copy of each warm start it was given.
class RecordingSolver final : public fc::MpcSolver {
 public:
  std::string_view name() const override { return "recording"; }
  void Solve(const fc::MpcProblem& problem, const fc::MpcSolution* warm_start,
             fc::MpcSolution* solution) override {
    warm_starts.push_back(warm_start ? *warm_start : fc::MpcSolution{});
    had_warm.push_back(warm_start != nullptr);
    fast.Solve(problem, warm_start, solution);
  }
  fc::FastSolver fast;
  std::vector<fc::MpcSolution> warm_starts;
  std::vector<bool> had_warm;
};

}  // namespace

TEST_CASE(
    "supervisor: the warm start carries the fast backend's multipliers, shifted by the distance travelled") {
  const fg::FrictionField field(UniformRoad());
  auto recording = std::make_unique<RecordingSolver>();
  RecordingSolver* rec = recording.get();
  fc::Supervisor sup(fc::SupervisorOptions{}, field, std::move(recording));
  const double v = 60.0 / 3.6;
  REQUIRE(sup.Update({0.0, v, 0.0}, Constant(30.0)).status == fc::SolveStatus::kSuccess);
  const fc::MpcSolution first = sup.plan();
  REQUIRE(first.multipliers_backend == "fast");
  REQUIRE(first.multipliers_per_node > 0);
  const double travelled = v * 0.05;
  REQUIRE(sup.Update({travelled, v, 0.0}, Constant(30.0)).status == fc::SolveStatus::kSuccess);
  REQUIRE(rec->had_warm.size() == 2);
  CHECK_FALSE(rec->had_warm[0]);
  REQUIRE(rec->had_warm[1]);
  const fc::MpcSolution& w = rec->warm_starts[1];
  fc::MpcSolution expect;
  fc::ShiftWarmStart(sup.problem(), first, travelled, &expect);
  CHECK(w.multipliers_backend == "fast");
  CHECK(w.multipliers_per_node == first.multipliers_per_node);
  CHECK(w.multipliers == expect.multipliers);
  CHECK(w.speed_mps == expect.speed_mps);
  CHECK(w.command_mps2 == expect.command_mps2);
}
