// Braking models of the supervisor (issue 11, controller::BrakingModel): what each one
// changes against the paper's scheme, checked against independent computations.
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
