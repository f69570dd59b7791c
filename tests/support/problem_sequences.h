// Test support (not production code): the closed-loop MPC problem sequences on which the
// backends are compared — tests/controller/fast_solver_test.cpp and
// bench/solver_compare_bench.cpp.
//
// A sequence is the list of MPC problems (40) met by a closed loop at 20 Hz on the MPC's
// own prediction model (apply the plan's first command to the particle model
// (3), RK4 in time from controller/particle_model.h), in AEB mode (§IX: braking target
// 30 m ahead, S* = 30 m while cruising, then shrinking) or in an ACC-like mode (a lead
// braking ahead: shrinking available distance, spatially varying m_lower). Every problem
// is built from controller::SupervisorOptions{} through controller::ConfigureProblem
// (N, δs, k_d, τ_av, a_cmax, V_min, weights, V_max = V_ref + offset: the supervisor's
// values), m_lower,i = max(0.05, m(s_i) − z_{1−α} a0) (37) and the terminal bound (32)
// from controller::TerminalSpeedSqBound when S* > S, else the in-horizon stop
// (§VII-D-2) at the nearest node. Friction work over the tail (33)-(34):
// m_W = g ∫ m by the trapezoid rule on cells <= 0.25 m and σ_W = g L a0 (fully
// correlated, the spatially uniform closed form of §IX). Assumptions of the generator
// (not the paper's): the friction-mean profiles and perturbation ranges of
// StandardSequenceMix, the lead's work–energy stop with a 2 m margin, S* >= 9.5 m (the
// supervisor brakes fully below 10 m; 9.5-10 m are kept as in-horizon stops at node 19),
// failure → full braking u = −g m_lower for that update, warm starts as the supervisor's
// (controller::ShiftWarmStart of the last successful plan by the distance travelled).
// Random perturbations come from gp::NormalRng::Uniform (mt19937_64's sequence is fixed
// by the standard, the mapping to [0, 1) is ours), so the problems are the same with
// every standard library.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "controller/mpc_problem.h"
#include "controller/mpc_solver.h"

namespace fasp::test_support {

/// One closed-loop sequence.
struct SequenceSpec {
  enum class Mode { kAeb, kAcc } mode = Mode::kAeb;
  /// α_T of (32), (37) in (0, 1) (§IX: 10 %).
  double risk = 0.10;
  /// Posterior mean friction and its std a0 (§IX: 0.8, 0.2/z_{0.975}).
  double mu_mean = 0.8;
  double mu_std = 0.2 / 1.959963984540054;
  /// V_0, V_ref [m/s] (§IX: 60, 70 km/h).
  double initial_speed_mps = 60.0 / 3.6;
  double ref_speed_mps = 70.0 / 3.6;
  /// AEB: braking starts at this position, target stop_distance_m ahead of it (§IX: 50 m,
  /// S* = 30 m).
  double braking_start_m = 50.0;
  double stop_distance_m = 30.0;
  /// ACC: initial gap to the lead, lead speed, lead deceleration from t = 1 s [m, m/s, m/s²].
  double lead_gap_m = 40.0;
  double lead_speed_mps = 15.0;
  double lead_decel_mps2 = 4.0;
  /// ACC: a patch [patch_from_m, patch_to_m] of mean patch_mu_mean (sigmoid edges, 3 m).
  double patch_from_m = 30.0, patch_to_m = 60.0, patch_mu_mean = 0.4;
  /// Offset added to the terminal bound (32) [m²/s²] (negative: towards infeasible).
  double terminal_offset_m2ps2 = 0.0;
  /// Closed-loop updates at most.
  int max_updates = 200;
};

/// The problems of one sequence and the ego position of each (for the warm-start shift).
struct ProblemSequence {
  std::vector<controller::MpcProblem> problems;
  std::vector<double> positions_m;
  std::size_t size() const { return problems.size(); }
};

/// Friction mean m(s) of the sequence.
double SequenceMean(const SequenceSpec& spec, double s_m);

/// Builds the MPC problem at ego position s, state (v, a) and available distance S*.
void BuildSequenceProblem(const SequenceSpec& spec, double s_m, double v_mps, double a_mps2,
                          double available_m, controller::MpcProblem* problem);

/// Runs one closed-loop sequence with `solver` and returns every problem met. Stops at
/// V <= V_f, after max_updates, or when S* < 9.5 m.
ProblemSequence GenerateSequence(const SequenceSpec& spec, controller::MpcSolver& solver);

/// The standard mix: AEB at risks {1, 5, 10, 50, 99} % and friction means {0.8, 0.5, 0.3},
/// some with terminal offsets towards infeasibility, plus ACC-like sequences with varying
/// lead braking and friction patches; 20 sequences per repeat. `seed` drives the
/// perturbations (gp::NormalRng::Uniform).
std::vector<SequenceSpec> StandardSequenceMix(int repeats, std::uint64_t seed);

/// Replays sequences as the closed loop solves them: each problem warm-started from the
/// last successful solution of the same sequence shifted by the distance travelled since
/// (controller::ShiftWarmStart; none when that is >= the horizon or nothing solved yet).
class WarmStarter {
 public:
  /// Forget the held plan (start of a sequence).
  void Reset() { have_ = false; }
  /// The warm start for a problem at ego position `position_m`, or null.
  const controller::MpcSolution* For(const controller::MpcProblem& problem, double position_m);
  /// Record the solution of the problem at `position_m` (kept only when it solved).
  void Record(const controller::MpcSolution& solution, double position_m);

 private:
  controller::MpcSolution plan_, warm_;
  double position_m_ = 0.0;
  bool have_ = false;
};

}  // namespace fasp::test_support
