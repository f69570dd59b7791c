// Private Ipopt TNLP adapter for the MPC problem (40): every callback delegates to
// internal::MpcNlp. Included only by ipopt_solver.cpp (Ipopt is linked PRIVATE).
#pragma once

#include <vector>

#include <IpTNLP.hpp>

#include "controller/mpc_nlp_internal.h"

namespace fasp::controller::internal {

class MpcTnlp : public Ipopt::TNLP {
 public:
  explicit MpcTnlp(MpcNlp* nlp) : nlp_(nlp) {}

  /// The starting point for the next solve (size num_variables()).
  std::vector<double>& start() { return start_; }
  const std::vector<double>& result() const { return result_; }
  double result_objective() const { return result_objective_; }
  bool finalized() const { return finalized_; }
  void Prepare();
  /// Multipliers of the last finalised solve, offered as the next starting point when
  /// use_duals() is set.
  void set_use_duals(bool on) { use_duals_ = on; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                          Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda,
                          Ipopt::Number* lambda) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Index nele_jac,
                  Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor, Ipopt::Index m,
              const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number* g, const Ipopt::Number* lambda, Ipopt::Number obj_value,
                         const Ipopt::IpoptData* ip_data, Ipopt::IpoptCalculatedQuantities* ip_cq) override;

 private:
  MpcNlp* nlp_;
  std::vector<double> start_;
  std::vector<double> result_;
  std::vector<double> z_lower_, z_upper_, lambda_;
  bool use_duals_ = false;
  double result_objective_ = 0.0;
  bool finalized_ = false;
};

}  // namespace fasp::controller::internal
