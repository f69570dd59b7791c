// Sparse NLP form of the MPC problem (40): see mpc_nlp_internal.h for the layout.
// Derivatives of the RK4 map (40b) come from the second-order forward-mode jets of
// rk4_internal.h, so the Jacobian and the Lagrangian Hessian are exact.
#include "controller/mpc_nlp_internal.h"

#include <algorithm>
#include <cstring>

namespace fasp::controller::internal {

void MpcNlp::Setup(const MpcProblem& problem) {
  p_ = &problem;
  n_ = problem.intervals;
  has_terminal_ = problem.terminal != TerminalKind::kNone;
  const auto n = static_cast<std::size_t>(n_);
  jet_v_.resize(n);
  jet_a_.resize(n);
  jet_x_.resize(4 * n);
  jets_valid_ = false;
}

int MpcNlp::jacobian_nonzeros() const {
  // dynamics: stage 0 two rows × 2, stages >= 1 two rows × 4; comfort: stage 0 rows × 1,
  // others × 2; terminal 1.
  return 4 + 8 * (n_ - 1) + 2 + 4 * (n_ - 1) + (has_terminal_ ? 1 : 0);
}

int MpcNlp::hessian_nonzeros() const {
  // stage blocks: 1 + 6 (N−1); slack diagonal N; jerk off-diagonal N−1; V_N diagonal 1.
  return 1 + 6 * (n_ - 1) + n_ + (n_ - 1) + 1;
}

void MpcNlp::Bounds(double* xl, double* xu, double* gl, double* gu) const {
  const MpcProblem& p = *p_;
  for (int i = 0; i < n_; ++i) {
    const double umax = p.gravity_mps2 * p.mu_lower[i];
    xl[U(i)] = -umax;
    xu[U(i)] = umax;
    xl[E(i)] = 0.0;
    xu[E(i)] = 1.0;
    xl[V(i + 1)] = p.min_speed_mps;
    xu[V(i + 1)] = p.max_speed_mps[i + 1];
    xl[A(i + 1)] = -kInf;
    xu[A(i + 1)] = kInf;
  }
  for (int r = 0; r < 2 * n_; ++r) gl[r] = gu[r] = 0.0;
  for (int r = 2 * n_; r < 4 * n_; ++r) {
    gl[r] = -kInf;
    gu[r] = p.comfort_accel_mps2;
  }
  if (p.terminal == TerminalKind::kTailBound) {
    gl[4 * n_] = -kInf;
    gu[4 * n_] = p.terminal_speed_sq_bound;
  } else if (p.terminal == TerminalKind::kInHorizonStop) {
    gl[4 * n_] = -kInf;
    gu[4 * n_] = p.stop_speed_mps;
  }
}

void MpcNlp::JacobianStructure(int* rows, int* cols) const {
  int k = 0;
  auto put = [&](int r, int c) {
    rows[k] = r;
    cols[k] = c;
    ++k;
  };
  for (int i = 0; i < n_; ++i) {
    const int rv = 2 * i, ra = 2 * i + 1;
    if (i == 0) {
      put(rv, U(0));
      put(rv, V(1));
      put(ra, U(0));
      put(ra, A(1));
    } else {
      put(rv, V(i));
      put(rv, A(i));
      put(rv, U(i));
      put(rv, V(i + 1));
      put(ra, V(i));
      put(ra, A(i));
      put(ra, U(i));
      put(ra, A(i + 1));
    }
  }
  for (int i = 0; i < n_; ++i) {
    const int rp = 2 * n_ + 2 * i, rm = rp + 1;
    if (i == 0) {
      put(rp, E(0));
      put(rm, E(0));
    } else {
      put(rp, A(i));
      put(rp, E(i));
      put(rm, A(i));
      put(rm, E(i));
    }
  }
  if (p_->terminal == TerminalKind::kTailBound) put(4 * n_, V(n_));
  if (p_->terminal == TerminalKind::kInHorizonStop) put(4 * n_, V(p_->stop_node));
}

void MpcNlp::HessianStructure(int* rows, int* cols) const {
  int k = 0;
  auto put = [&](int r, int c) {
    rows[k] = r;
    cols[k] = c;
    ++k;
  };
  for (int i = 0; i < n_; ++i) {
    if (i == 0) {
      put(U(0), U(0));
    } else {
      const int idx[3] = {V(i), A(i), U(i)};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c <= r; ++c) put(idx[r], idx[c]);
    }
    put(E(i), E(i));
    if (i >= 1) put(U(i), U(i - 1));
  }
  put(V(n_), V(n_));
}

double MpcNlp::StageSpeed(const double* x, int k) const {
  return k == 0 ? p_->initial_speed_mps : x[V(k)];
}
double MpcNlp::StageAccel(const double* x, int k) const {
  return k == 0 ? p_->initial_accel_mps2 : x[A(k)];
}

double MpcNlp::Objective(const double* x) const {
  const MpcProblem& p = *p_;
  const double ds = p.step_m;
  const MpcWeights& w = p.weights;
  double j = 0.0;
  for (int k = 0; k <= n_; ++k) {
    const double e = StageSpeed(x, k) - p.ref_speed_mps[k];
    j += w.speed * e * e * ds;
  }
  for (int i = 0; i < n_; ++i) {
    const double u = x[U(i)], eps = x[E(i)];
    j += (w.slack * eps * eps + w.input * u * u) * ds;
    if (i + 1 < n_) {
      const double du = x[U(i + 1)] - u;
      j += w.jerk * du * du / ds;
    }
  }
  return j;
}

void MpcNlp::Gradient(const double* x, double* grad) const {
  const MpcProblem& p = *p_;
  const double ds = p.step_m;
  const MpcWeights& w = p.weights;
  const double cj = 2.0 * w.jerk / ds;
  for (int i = 0; i < n_; ++i) {
    grad[U(i)] = 2.0 * w.input * ds * x[U(i)];
    grad[E(i)] = 2.0 * w.slack * ds * x[E(i)];
    grad[V(i + 1)] = 2.0 * w.speed * ds * (x[V(i + 1)] - p.ref_speed_mps[i + 1]);
    grad[A(i + 1)] = 0.0;
  }
  for (int i = 0; i + 1 < n_; ++i) {
    const double d = cj * (x[U(i + 1)] - x[U(i)]);
    grad[U(i)] -= d;
    grad[U(i + 1)] += d;
  }
}

void MpcNlp::UpdateJets(const double* x) {
  const std::size_t nx = static_cast<std::size_t>(4 * n_);
  if (jets_valid_ && std::memcmp(jet_x_.data(), x, nx * sizeof(double)) == 0) return;
  std::memcpy(jet_x_.data(), x, nx * sizeof(double));
  const MpcProblem& p = *p_;
  for (int i = 0; i < n_; ++i) {
    const Jet2 v = Jet2::Variable(StageSpeed(x, i), 0);
    const Jet2 a = Jet2::Variable(StageAccel(x, i), 1);
    const Jet2 u = Jet2::Variable(x[U(i)], 2);
    Rk4(p.drag_per_m, p.lag_s, p.step_m, v, a, u, &jet_v_[i], &jet_a_[i]);
  }
  jets_valid_ = true;
}

void MpcNlp::Constraints(const double* x, double* g) {
  const MpcProblem& p = *p_;
  for (int i = 0; i < n_; ++i) {
    double vn = 0.0, an = 0.0;
    Rk4(p.drag_per_m, p.lag_s, p.step_m, StageSpeed(x, i), StageAccel(x, i), x[U(i)], &vn, &an);
    g[2 * i] = x[V(i + 1)] - vn;
    g[2 * i + 1] = x[A(i + 1)] - an;
  }
  const double c = p.comfort_accel_mps2;
  for (int i = 0; i < n_; ++i) {
    const double a = StageAccel(x, i);
    const double blend = (p.gravity_mps2 * p.mu_lower[i] - c) * x[E(i)];
    g[2 * n_ + 2 * i] = a - blend;
    g[2 * n_ + 2 * i + 1] = -a - blend;
  }
  if (p.terminal == TerminalKind::kTailBound) g[4 * n_] = x[V(n_)] * x[V(n_)];
  if (p.terminal == TerminalKind::kInHorizonStop) g[4 * n_] = x[V(p.stop_node)];
}

void MpcNlp::Jacobian(const double* x, double* values) {
  UpdateJets(x);
  const MpcProblem& p = *p_;
  int k = 0;
  for (int i = 0; i < n_; ++i) {
    const Jet2& fv = jet_v_[i];
    const Jet2& fa = jet_a_[i];
    if (i == 0) {
      values[k++] = -fv.g[2];
      values[k++] = 1.0;
      values[k++] = -fa.g[2];
      values[k++] = 1.0;
    } else {
      values[k++] = -fv.g[0];
      values[k++] = -fv.g[1];
      values[k++] = -fv.g[2];
      values[k++] = 1.0;
      values[k++] = -fa.g[0];
      values[k++] = -fa.g[1];
      values[k++] = -fa.g[2];
      values[k++] = 1.0;
    }
  }
  const double c = p.comfort_accel_mps2;
  for (int i = 0; i < n_; ++i) {
    const double de = -(p.gravity_mps2 * p.mu_lower[i] - c);
    if (i == 0) {
      values[k++] = de;
      values[k++] = de;
    } else {
      values[k++] = 1.0;
      values[k++] = de;
      values[k++] = -1.0;
      values[k++] = de;
    }
  }
  if (p.terminal == TerminalKind::kTailBound) values[k++] = 2.0 * x[V(n_)];
  if (p.terminal == TerminalKind::kInHorizonStop) values[k++] = 1.0;
}

void MpcNlp::Hessian(const double* x, double sigma, const double* lambda, double* values) {
  UpdateJets(x);
  const MpcProblem& p = *p_;
  const double ds = p.step_m;
  const MpcWeights& w = p.weights;
  const double hv = sigma * 2.0 * w.speed * ds;
  const double hu = sigma * 2.0 * w.input * ds;
  const double he = sigma * 2.0 * w.slack * ds;
  const double hj = sigma * 2.0 * w.jerk / ds;
  auto jerk_diag = [&](int i) { return hj * static_cast<double>((i >= 1 ? 1 : 0) + (i + 1 < n_ ? 1 : 0)); };
  int k = 0;
  for (int i = 0; i < n_; ++i) {
    const double lv = lambda[2 * i], la = lambda[2 * i + 1];
    const Jet2& fv = jet_v_[i];
    const Jet2& fa = jet_a_[i];
    if (i == 0) {
      values[k++] = -lv * fv.h[5] - la * fa.h[5] + hu + jerk_diag(0);
    } else {
      for (int e = 0; e < 6; ++e) values[k + e] = -lv * fv.h[e] - la * fa.h[e];
      values[k + 0] += hv;
      values[k + 5] += hu + jerk_diag(i);
      k += 6;
    }
    values[k++] = he;
    if (i >= 1) values[k++] = -hj;
  }
  double vn = hv;
  if (p.terminal == TerminalKind::kTailBound) vn += 2.0 * lambda[4 * n_];
  values[k++] = vn;
}

void MpcNlp::Pack(const std::vector<double>& speed, const std::vector<double>& accel,
                  const std::vector<double>& command, const std::vector<double>& slack, double* x) const {
  for (int i = 0; i < n_; ++i) {
    x[U(i)] = command[i];
    x[E(i)] = slack[i];
    x[V(i + 1)] = speed[i + 1];
    x[A(i + 1)] = accel[i + 1];
  }
}

void MpcNlp::Unpack(const double* x, std::vector<double>* speed, std::vector<double>* accel,
                    std::vector<double>* command, std::vector<double>* slack) const {
  const auto n = static_cast<std::size_t>(n_);
  speed->resize(n + 1);
  accel->resize(n + 1);
  command->resize(n);
  slack->resize(n);
  (*speed)[0] = p_->initial_speed_mps;
  (*accel)[0] = p_->initial_accel_mps2;
  for (int i = 0; i < n_; ++i) {
    (*command)[i] = x[U(i)];
    (*slack)[i] = x[E(i)];
    (*speed)[i + 1] = x[V(i + 1)];
    (*accel)[i + 1] = x[A(i + 1)];
  }
}

void MpcNlp::DefaultStart(double* x) const {
  const MpcProblem& p = *p_;
  double v = p.initial_speed_mps, a = p.initial_accel_mps2;
  for (int i = 0; i < n_; ++i) {
    double vn = 0.0, an = 0.0;
    Rk4(p.drag_per_m, p.lag_s, p.step_m, v, a, 0.0, &vn, &an);
    vn = std::clamp(vn, p.min_speed_mps, p.max_speed_mps[i + 1]);
    x[U(i)] = 0.0;
    x[E(i)] = 0.0;
    x[V(i + 1)] = vn;
    x[A(i + 1)] = an;
    v = vn;
    a = an;
  }
}

}  // namespace fasp::controller::internal
