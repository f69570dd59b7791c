// Closed-loop MPC problem sequences for comparing backends (see problem_sequences.h).
#include "tests/support/problem_sequences.h"

#include <algorithm>
#include <cmath>

#include "controller/particle_model.h"
#include "controller/supervisor.h"
#include "controller/tail_constraint.h"
#include "gp/friction_field.h"
#include "gp/normal.h"
#include "gp/normal_rng.h"

namespace fasp::test_support {
namespace fc = fasp::controller;

namespace {

// The options every problem is built from (the supervisor's defaults, V_ref per spec).
fc::SupervisorOptions Options(const SequenceSpec& spec) {
  fc::SupervisorOptions o;
  o.risk = spec.risk;
  o.ref_speed_mps = spec.ref_speed_mps;
  return o;
}

}  // namespace

double SequenceMean(const SequenceSpec& spec, double s_m) {
  if (spec.mode == SequenceSpec::Mode::kAeb) return spec.mu_mean;
  auto sig = [](double x) { return 1.0 / (1.0 + std::exp(-x / 3.0)); };
  const double w = sig(s_m - spec.patch_from_m) * sig(spec.patch_to_m - s_m);
  return spec.mu_mean + (spec.patch_mu_mean - spec.mu_mean) * w;
}

void BuildSequenceProblem(const SequenceSpec& spec, double s_m, double v_mps, double a_mps2,
                          double available_m, fc::MpcProblem* p) {
  const fc::SupervisorOptions o = Options(spec);
  fc::ConfigureProblem(o, p);
  const double z = gp::NormalQuantile(1.0 - spec.risk);
  const double g = p->gravity_mps2;
  p->initial_speed_mps = v_mps;
  p->initial_accel_mps2 = a_mps2;
  for (int i = 0; i <= p->intervals; ++i)
    p->mu_lower[i] = std::max(0.05, SequenceMean(spec, s_m + p->step_m * i) - z * spec.mu_std);
  if (available_m > o.horizon_m) {
    // (33)-(34) over the tail [s + S, s + S*], then (32).
    const double len = available_m - o.horizon_m;
    const int cells = std::max(1, static_cast<int>(std::ceil(len / 0.25)));
    const double dx = len / cells;
    double integral = 0.0;
    for (int k = 0; k <= cells; ++k) {
      const double wk = (k == 0 || k == cells) ? 0.5 : 1.0;
      integral += wk * SequenceMean(spec, s_m + o.horizon_m + k * dx) * dx;
    }
    gp::WorkStats work;
    work.mean_J_per_kg = g * integral;
    work.std_J_per_kg = g * spec.mu_std * len;
    p->terminal = fc::TerminalKind::kTailBound;
    p->terminal_speed_sq_bound =
        fc::TerminalSpeedSqBound(work, o.target_speed_mps, spec.risk) + spec.terminal_offset_m2ps2;
  } else {
    p->terminal = fc::TerminalKind::kInHorizonStop;
    p->stop_node = std::clamp(static_cast<int>(std::lround(available_m / p->step_m)), 1, p->intervals);
    p->stop_speed_mps = o.target_speed_mps;
  }
}

const fc::MpcSolution* WarmStarter::For(const fc::MpcProblem& problem, double position_m) {
  if (!have_) return nullptr;
  const double travelled = position_m - position_m_;
  if (!(travelled >= 0.0) || travelled >= problem.step_m * problem.intervals) return nullptr;
  fc::ShiftWarmStart(problem, plan_, travelled, &warm_);
  return &warm_;
}

void WarmStarter::Record(const fc::MpcSolution& solution, double position_m) {
  if (!solution.ok()) return;
  plan_ = solution;
  position_m_ = position_m;
  have_ = true;
}

ProblemSequence GenerateSequence(const SequenceSpec& spec, fc::MpcSolver& solver) {
  const fc::SupervisorOptions o = Options(spec);
  const double g = gp::kGravity_mps2;
  const double vf = o.target_speed_mps;
  fc::ParticleState x{0.0, spec.initial_speed_mps, 0.0};
  double time = 0.0;
  double lead_s = spec.lead_gap_m, lead_v = spec.lead_speed_mps;
  ProblemSequence out;
  fc::MpcProblem p;
  fc::MpcSolution plan;
  WarmStarter warm;
  for (int k = 0; k < spec.max_updates; ++k) {
    double available;
    if (spec.mode == SequenceSpec::Mode::kAeb) {
      available = x.position_m < spec.braking_start_m
                      ? spec.stop_distance_m
                      : spec.braking_start_m + spec.stop_distance_m - x.position_m;
    } else {
      // Lead braking at the friction mean ahead of it: stopping distance by work–energy.
      const double lead_stop = lead_v * lead_v / (2.0 * g * SequenceMean(spec, lead_s));
      available = lead_s + lead_stop - x.position_m - 2.0;
    }
    if (available < 9.5 || x.speed_mps <= vf) break;
    BuildSequenceProblem(spec, x.position_m, x.speed_mps, x.accel_mps2, available, &p);
    out.problems.push_back(p);
    out.positions_m.push_back(x.position_m);
    solver.Solve(p, warm.For(p, x.position_m), &plan);
    warm.Record(plan, x.position_m);
    const double u = plan.ok() ? plan.command_mps2[0] : -g * p.mu_lower[0];
    // 0.05 s of (3) in time: RK4 with 10 substeps, the command held.
    for (int j = 0; j < 10; ++j) x = fc::ParticleRk4Step(o.drag_per_m, o.lag_s, 0.005, x, u);
    time += 0.05;
    if (spec.mode == SequenceSpec::Mode::kAcc) {
      if (time > 1.0) lead_v = std::max(0.0, lead_v - spec.lead_decel_mps2 * 0.05);
      lead_s += lead_v * 0.05;
    }
  }
  return out;
}

std::vector<SequenceSpec> StandardSequenceMix(int repeats, std::uint64_t seed) {
  std::vector<SequenceSpec> specs;
  gp::NormalRng rng(seed);
  auto unit = [&rng] { return rng.Uniform(); };
  const double risks[] = {0.01, 0.05, 0.10, 0.50, 0.99};
  for (int r = 0; r < repeats; ++r) {
    for (double risk : risks) {
      for (double mu : {0.8, 0.5, 0.3}) {
        SequenceSpec aeb;
        aeb.risk = risk;
        aeb.mu_mean = mu;
        aeb.mu_std = (mu / 4.0) / 1.959963984540054;
        aeb.initial_speed_mps = (45.0 + 25.0 * unit()) / 3.6;
        aeb.braking_start_m = 35.0 + 20.0 * unit();
        aeb.stop_distance_m = 25.0 + 10.0 * unit();
        aeb.terminal_offset_m2ps2 = unit() < 0.3 ? -20.0 * unit() : 0.0;
        specs.push_back(aeb);
      }
      SequenceSpec acc;
      acc.mode = SequenceSpec::Mode::kAcc;
      acc.risk = risk;
      acc.initial_speed_mps = (50.0 + 30.0 * unit()) / 3.6;
      acc.ref_speed_mps = 80.0 / 3.6;
      acc.lead_gap_m = 30.0 + 30.0 * unit();
      acc.lead_speed_mps = 10.0 + 10.0 * unit();
      acc.lead_decel_mps2 = 2.0 + 6.0 * unit();
      acc.patch_from_m = 20.0 + 40.0 * unit();
      acc.patch_to_m = acc.patch_from_m + 10.0 + 30.0 * unit();
      acc.patch_mu_mean = 0.2 + 0.5 * unit();
      specs.push_back(acc);
    }
  }
  return specs;
}

}  // namespace fasp::test_support
