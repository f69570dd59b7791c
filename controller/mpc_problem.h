// The discrete chance-constrained MPC problem (40), described once with no solver
// type in it. Spatial domain: N intervals of δs, nodes ρ_i = i δs, i = 0..N.
//
//   states  x_i = [V_i, a_v,i]  (i = 0..N),   input u_i = a_vd,i, slack ε_i (i = 0..N-1)
//   dynamics (40b): x_{i+1} = F(x_i, u_i), RK4 over δs of dx/ds = f(x,u)/V (6) with
//            f = [a_v − k_d V², (u − a_v)/τ_av] (3)
//   (40c) V_min <= V_i <= V_max,i              (i = 1..N)
//   (40d) |a_v,i| <= a_cmax + (g m_lower,i − a_cmax) ε_i, 0 <= ε_i <= 1  (i = 0..N-1)
//   (40e) |u_i| <= g m_lower,i                 (i = 0..N-1)
//   (40f) terminal, one of:
//         kTailBound      V_N² <= terminal_speed_sq_bound   (eq. 32)
//         kInHorizonStop  V_stop_node <= stop_speed_mps     (§VII-D-2)
//         kNone           nothing
//   (40g) x_0 = x_init
//   cost (40a): W_V (V_N − Vref_N)² δs + Σ_{i<N} [W_V (V_i − Vref_i)² + W_a ε_i² + W_U u_i²] δs
//               + Σ_{i<N−1} W_j (u_{i+1} − u_i)² / δs
#pragma once

#include <vector>

namespace fasp::controller {

enum class TerminalKind { kNone, kTailBound, kInHorizonStop };

struct MpcWeights {
  /// W_V (eq. 40a, §IX). >= 0.
  double speed = 1.0;
  /// W_U (eq. 40a, §IX). >= 0.
  double input = 0.25;
  /// W_a, comfort-slack weight (eq. 40a, §IX). >= 0.
  double slack = 10.0;
  /// W_j = 10 δs² with δs = 0.5 m (eq. 40a, §IX). >= 0.
  double jerk = 10.0 * 0.5 * 0.5;
};

struct MpcProblem {
  /// N, number of spatial intervals. >= 2.
  int intervals = 20;
  /// δs [m]. > 0.
  double step_m = 0.5;
  /// g [m/s²].
  double gravity_mps2 = 9.81;
  /// k_d (eq. 3) [1/m]. >= 0.
  double drag_per_m = 0.0;
  /// τ_av (eq. 3) [s]. > 0.
  double lag_s = 0.2;
  /// a_cmax (eq. 35) [m/s²].
  double comfort_accel_mps2 = 2.0;
  /// V_min (eq. 39) [m/s]. > 0.
  double min_speed_mps = 1.0;
  MpcWeights weights;

  /// x_init (40g).
  double initial_speed_mps = 0.0;
  double initial_accel_mps2 = 0.0;

  /// Per node, size N+1: V_ref,i, V_max,i, m_lower,i.
  std::vector<double> ref_speed_mps;
  std::vector<double> max_speed_mps;
  std::vector<double> mu_lower;

  TerminalKind terminal = TerminalKind::kNone;
  /// Right side of (32)/(40f) [m²/s²] (kTailBound).
  double terminal_speed_sq_bound = 0.0;
  /// Node index of ρ* and V_f (kInHorizonStop).
  int stop_node = 0;
  double stop_speed_mps = 0.0;

  /// Resizes the per-node vectors to N+1 (no reallocation when the size is unchanged).
  void Resize(int intervals);
  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// Real-axis stability limit of the classic RK4 step: its amplification factor
/// R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 on y' = λ y (z = h λ) has |R(z)| <= 1 for real z in
/// [−kRk4StabilityLimit, 0] and R(z) > 1 below; the limit is the real root of
/// z³ + 4 z² + 12 z + 24 = 0 (R(z) = 1, z ≠ 0).
inline constexpr double kRk4StabilityLimit = 2.785293563405282;

/// Smallest actuator lag τ_av [s] for which one RK4 step of length `step` of the lag mode
/// of (3) decays instead of growing: in time (da/dt = −a/τ_av, step h [s], speed 1) or
/// in space (da/ds = −a/(τ_av V) of (6), step δs [m] at speed V [m/s]):
/// τ_av >= step / (kRk4StabilityLimit · speed). Below it the discrete model predicts an
/// acceleration that runs away from its command, growing by R(−step/(τ_av V)) per step.
double MinStableLagS(double step, double speed = 1.0);

/// One RK4 step over δs of (6): returns x_{i+1} for x_i = (v, a), input u.
void Rk4Step(const MpcProblem& problem, double v, double a, double u, double* v_next, double* a_next);

/// Objective (40a) of a candidate, evaluated independently of any solver.
double Objective(const MpcProblem& problem, const std::vector<double>& speed_mps,
                 const std::vector<double>& command_mps2, const std::vector<double>& slack);

}  // namespace fasp::controller
