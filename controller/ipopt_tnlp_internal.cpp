// Private Ipopt TNLP adapter for the MPC problem (40): delegates to internal::MpcNlp.
#include "controller/ipopt_tnlp_internal.h"

#include <cmath>

namespace fasp::controller::internal {
namespace {

bool AllFinite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

}  // namespace

void MpcTnlp::Prepare() {
  const auto n = static_cast<std::size_t>(nlp_->num_variables());
  start_.resize(n);
  result_.resize(n);
  z_lower_.resize(n);
  z_upper_.resize(n);
  lambda_.resize(static_cast<std::size_t>(nlp_->num_constraints()));
  finalized_ = false;
}

bool MpcTnlp::get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                           IndexStyleEnum& index_style) {
  n = nlp_->num_variables();
  m = nlp_->num_constraints();
  nnz_jac_g = nlp_->jacobian_nonzeros();
  nnz_h_lag = nlp_->hessian_nonzeros();
  index_style = C_STYLE;
  return true;
}

bool MpcTnlp::get_bounds_info(Ipopt::Index, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                              Ipopt::Number* g_l, Ipopt::Number* g_u) {
  nlp_->Bounds(x_l, x_u, g_l, g_u);
  return true;
}

bool MpcTnlp::get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                                 Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda,
                                 Ipopt::Number* lambda) {
  if ((init_z || init_lambda) && !use_duals_) return false;
  if (init_x)
    for (Ipopt::Index i = 0; i < n; ++i) x[i] = start_[i];
  if (init_z)
    for (Ipopt::Index i = 0; i < n; ++i) {
      z_L[i] = z_lower_[i];
      z_U[i] = z_upper_[i];
    }
  if (init_lambda)
    for (Ipopt::Index i = 0; i < m; ++i) lambda[i] = lambda_[i];
  return true;
}

bool MpcTnlp::eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) {
  obj_value = nlp_->Objective(x);
  return std::isfinite(obj_value) && AllFinite(x, n);
}

bool MpcTnlp::eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) {
  nlp_->Gradient(x, grad_f);
  return AllFinite(grad_f, n);
}

bool MpcTnlp::eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) {
  nlp_->Constraints(x, g);
  return AllFinite(g, m);
}

bool MpcTnlp::eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index nele_jac,
                         Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) {
  if (values == nullptr) {
    nlp_->JacobianStructure(iRow, jCol);
    return true;
  }
  nlp_->Jacobian(x, values);
  return AllFinite(values, nele_jac);
}

bool MpcTnlp::eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index,
                     const Ipopt::Number* lambda, bool, Ipopt::Index nele_hess, Ipopt::Index* iRow,
                     Ipopt::Index* jCol, Ipopt::Number* values) {
  if (values == nullptr) {
    nlp_->HessianStructure(iRow, jCol);
    return true;
  }
  nlp_->Hessian(x, obj_factor, lambda, values);
  return AllFinite(values, nele_hess);
}

void MpcTnlp::finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                                const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                                const Ipopt::Number*, const Ipopt::Number* lambda, Ipopt::Number obj_value,
                                const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) {
  for (Ipopt::Index i = 0; i < n; ++i) {
    result_[i] = x[i];
    z_lower_[i] = z_L[i];
    z_upper_[i] = z_U[i];
  }
  for (Ipopt::Index i = 0; i < m; ++i) lambda_[i] = lambda[i];
  result_objective_ = obj_value;
  finalized_ = true;
}

}  // namespace fasp::controller::internal
