// The MPC problem (40) as a sparse NLP, independent of any solver library: variable
// layout, bounds, objective (40a) and gradient, constraints (40b), (40d), (40f) with their
// exact sparse Jacobian, and the exact Hessian of the Lagrangian. The Ipopt TNLP adapter
// only delegates here; the derivative test checks this class against finite differences.
//
// Variables (x_0 is fixed by (40g) and is not a variable), per stage i = 0..N-1:
//   x[4i] = u_i,  x[4i+1] = ε_i,  x[4i+2] = V_{i+1},  x[4i+3] = a_{v,i+1}
// Variable bounds: (40c) V_min <= V_k <= V_max,k; (40e) |u_i| <= g m_lower,i; 0 <= ε_i <= 1;
// a_{v,k} free.
// Constraints:
//   rows 2i, 2i+1 (i < N):      V_{i+1} − F_V(x_i, u_i) = 0,  a_{i+1} − F_a(x_i, u_i) = 0  (40b)
//   rows 2N+2i, 2N+2i+1 (i < N): ±a_i − (g m_lower,i − a_cmax) ε_i <= a_cmax         (40d)
//   row 4N (when a terminal constraint exists):
//     kTailBound:     V_N² <= terminal_speed_sq_bound                                  (32)
//     kInHorizonStop: V_stop_node <= stop_speed_mps
#pragma once

#include <vector>

#include "controller/mpc_problem.h"
#include "controller/rk4_internal.h"

namespace fasp::controller::internal {

class MpcNlp {
 public:
  /// Value used for an infinite bound (Ipopt's default nlp_{lower,upper}_bound_inf).
  static constexpr double kInf = 1e19;

  /// Binds the problem (kept by reference until the next Setup) and sizes the buffers;
  /// no allocation when N is unchanged.
  void Setup(const MpcProblem& problem);

  int num_variables() const { return 4 * n_; }
  int num_constraints() const { return 4 * n_ + (has_terminal_ ? 1 : 0); }
  int jacobian_nonzeros() const;
  int hessian_nonzeros() const;

  static int U(int i) { return 4 * i; }
  static int E(int i) { return 4 * i + 1; }
  /// k = 1..N.
  static int V(int k) { return 4 * k - 2; }
  static int A(int k) { return 4 * k - 1; }

  void Bounds(double* x_lower, double* x_upper, double* g_lower, double* g_upper) const;
  void JacobianStructure(int* rows, int* cols) const;
  /// Lower triangle (row >= col).
  void HessianStructure(int* rows, int* cols) const;

  double Objective(const double* x) const;
  void Gradient(const double* x, double* grad) const;
  void Constraints(const double* x, double* g);
  void Jacobian(const double* x, double* values);
  void Hessian(const double* x, double obj_factor, const double* lambda, double* values);

  /// Packs (speed N+1, accel N+1, command N, slack N) into x (node 0 ignored).
  void Pack(const std::vector<double>& speed, const std::vector<double>& accel,
            const std::vector<double>& command, const std::vector<double>& slack, double* x) const;
  /// Unpacks x; node 0 is x_init.
  void Unpack(const double* x, std::vector<double>* speed, std::vector<double>* accel,
              std::vector<double>* command, std::vector<double>* slack) const;
  /// A starting point without a warm start: u = 0, ε = 0, states from forward RK4
  /// (clamped into the speed bounds).
  void DefaultStart(double* x) const;

 private:
  double StageSpeed(const double* x, int k) const;
  double StageAccel(const double* x, int k) const;
  /// Jets of F_V, F_a for every stage at x (recomputed only when x changes).
  void UpdateJets(const double* x);

  const MpcProblem* p_ = nullptr;
  int n_ = 0;
  bool has_terminal_ = false;
  std::vector<Jet2> jet_v_;
  std::vector<Jet2> jet_a_;
  std::vector<double> jet_x_;
  bool jets_valid_ = false;
};

}  // namespace fasp::controller::internal
