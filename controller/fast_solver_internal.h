// Internals of the fast MPC backend that need tests (tests/controller/fast_solver_test.cpp).
//
// * Rk4Lagrangian (= Rk4Sensitivities + Rk4LagrangianHessian, which the backend calls
//   separately): one RK4 step over δs of (6) with f from (3) (paper §IV; right side
//   internal::SpatialRhs of controller/particle_model.h, the same expressions as the
//   RK4 of rk4_internal.h), its Jacobian and the λ-weighted Hessian λᵀ∇²F over (V, a, u),
//   by forward sensitivities through the four stages and an adjoint sweep for the second
//   derivatives (hand-derived; checked against the jets of rk4_internal.h in the tests).
// The closed-loop problem sequences that compare backends are test support
// (tests/support/problem_sequences.h), not production code.
#pragma once

#include "controller/particle_model.h"

namespace fasp::controller::internal {

/// Two doubles in one SSE2 register (GCC/Clang vector extension): the (V, a) pairs of the
/// sweeps below are computed lane by lane with the same operations as scalars, so the
/// values are the same bits, in about half the instructions.
typedef double Pair __attribute__((vector_size(16)));

/// The constants of an RK4 step of length h for lag τ_av: the same expressions the step
/// would evaluate itself, computed once per problem instead of once per stage (three
/// divisions of the ~7 a stage's sweep has).
struct Rk4Constants {
  double h, inv_lag;
  double c[4];    // stage offsets 0, h/2, h/2, h
  double wgt[4];  // weights h/6, h/3, h/3, h/6
};
inline Rk4Constants MakeRk4Constants(double lag_s, double h) {
  return {h, 1.0 / lag_s, {0.0, 0.5 * h, 0.5 * h, h}, {h / 6.0, h / 3.0, h / 3.0, h / 6.0}};
}

/// The quantities of one RK4 step's forward sweep that its λ-weighted Hessian needs
/// (stage points, their sensitivities and the right side's Jacobians): the fast backend
/// linearises every stage once per Newton step but needs the Hessian only when it forms
/// a Newton system, not at the point it returns.
struct Rk4Stash {
  Pair d[4][3];     // column m of D_j = ∂(V_j, a_j)/∂(V, a, u) at stage j
  double xa[4];     // a_j of the stage points
  double inv_v[4];  // 1/V_j
  double fx[4][4];  // Df_x(ξ_j) = [f_V,V f_V,a; f_a,V f_a,a], row-major
  double u;
};

/// x_{i+1} = F(x, u) (f) and ∂F/∂(V, a, u) (jac, row-major 2×3) for one RK4 step of
/// length h, by forward sensitivities through the four stages; `stash` receives what
/// Rk4LagrangianHessian needs.
inline void Rk4Sensitivities(double drag_per_m, const Rk4Constants& k, double v, double a, double u,
                             double f[2], double jac[6], Rk4Stash* stash) {
  const double inv_lag = k.inv_lag;
  const double* c = k.c;
  const double* wgt = k.wgt;
  const Pair e[3] = {{1.0, 0.0}, {0.0, 1.0}, {0.0, 0.0}};
  // Stage points ξ_j = (V_j, a_j), their derivatives D_j (2×3, by columns) wrt (V, a, u)
  // and the stage slopes k_j and their derivatives dk_j (by columns).
  double xv[4];
  double* xa = stash->xa;
  Pair(*d)[3] = stash->d;
  double kv[4], ka[4];
  Pair dk[4][3];
  xv[0] = v;
  xa[0] = a;
  d[0][0] = e[0];
  d[0][1] = e[1];
  d[0][2] = e[2];
#pragma GCC unroll 4
  for (int j = 0; j < 4; ++j) {
    if (j > 0) {
      xv[j] = v + c[j] * kv[j - 1];
      xa[j] = a + c[j] * ka[j - 1];
#pragma GCC unroll 3
      for (int m = 0; m < 3; ++m) d[j][m] = e[m] + c[j] * dk[j - 1][m];
    }
    SpatialRhs(drag_per_m, inv_lag, xv[j], xa[j], u, &kv[j], &ka[j]);
    const double iv = 1.0 / xv[j];
    double* fx = stash->fx[j];
    stash->inv_v[j] = iv;
    fx[0] = -xa[j] * iv * iv - drag_per_m;     // ∂f_V/∂V
    fx[1] = iv;                                // ∂f_V/∂a
    fx[2] = -inv_lag * (u - xa[j]) * iv * iv;  // ∂f_a/∂V
    fx[3] = -inv_lag * iv;                     // ∂f_a/∂a
    const double fu = inv_lag * iv;            // ∂f_a/∂u
    // dk_j = Df_x D_j + [0; f_u] e_uᵀ, column by column: (f_VV, f_aV) d_V + (f_Va, f_aa) d_a.
    const Pair col_v = {fx[0], fx[2]}, col_a = {fx[1], fx[3]};
#pragma GCC unroll 3
    for (int m = 0; m < 3; ++m) {
      dk[j][m] = col_v * d[j][m][0] + col_a * d[j][m][1];
      if (m == 2) dk[j][m][1] += fu;
    }
  }
  // Same operation order as internal::Rk4 (rk4_internal.h): bit-identical values.
  const double w6 = wgt[0];  // h/6
  f[0] = v + w6 * (kv[0] + 2.0 * kv[1] + 2.0 * kv[2] + kv[3]);
  f[1] = a + w6 * (ka[0] + 2.0 * ka[1] + 2.0 * ka[2] + ka[3]);
#pragma GCC unroll 3
  for (int m = 0; m < 3; ++m) {
    Pair jm = e[m];
#pragma GCC unroll 4
    for (int j = 0; j < 4; ++j) jm += wgt[j] * dk[j][m];
    jac[m] = jm[0];
    jac[3 + m] = jm[1];
  }
  stash->u = u;
}

/// λᵀ∇²F over (V, a, u) (hess, row-major 3×3, symmetric) of the step whose forward sweep
/// filled `stash`, by an adjoint sweep through the four stages.
inline void Rk4LagrangianHessian(const Rk4Constants& k, const Rk4Stash& stash, double lam_v, double lam_a,
                                 double hess[9]) {
  const double u = stash.u, inv_lag = k.inv_lag;
  const double* c = k.c;
  const double* wgt = k.wgt;
  const double* xa = stash.xa;
  // Adjoint weights β_j = (β_V, β_a) on k_j: β_3 = w_3 λ,
  // β_j = w_j λ + c_{j+1} Df_x(ξ_{j+1})ᵀ β_{j+1}.
  const Pair lam = {lam_v, lam_a};
  Pair b[4];
  b[3] = wgt[3] * lam;
#pragma GCC unroll 3
  for (int j = 2; j >= 0; --j) {
    const double* fx = stash.fx[j + 1];
    const Pair row_v = {fx[0], fx[1]}, row_a = {fx[2], fx[3]};  // rows of Df_x
    b[j] = wgt[j] * lam + c[j + 1] * (row_v * b[j + 1][0] + row_a * b[j + 1][1]);
  }
  // Entries (0,0)(0,1), (1,1)(1,2) and (0,2)(2,2) of the upper triangle, in pairs.
  Pair h01 = {0.0, 0.0}, h12 = {0.0, 0.0}, h02_22 = {0.0, 0.0};
#pragma GCC unroll 4
  for (int j = 0; j < 4; ++j) {
    // M = β_V ∇²f_V + β_a ∇²f_a over (V_ξ, a_ξ, u); only the V row/column is nonzero:
    // M = [m_vv m_va m_vu; m_va 0 0; m_vu 0 0]. With Dz_j = [d_V; d_a; e_u] (rows
    // ∂V_j/∂z, ∂a_j/∂z, e_u): Dzᵀ M Dz = d_V tᵀ + w d_Vᵀ, w = m_va d_a + m_vu e_u,
    // t = m_vv d_V + w; entry (p, q) += d_V,p t_q + w_p d_V,q.
    const double iv = stash.inv_v[j];
    const double iv2 = iv * iv, iv3 = iv2 * iv;
    const double bv = b[j][0], ba = b[j][1];
    const double mvv = bv * 2.0 * xa[j] * iv3 + ba * 2.0 * inv_lag * (u - xa[j]) * iv3;
    const double mva = -bv * iv2 + ba * inv_lag * iv2;
    const double mvu = -ba * inv_lag * iv2;
    const Pair* dj = stash.d[j];
    const double dv[3] = {dj[0][0], dj[1][0], dj[2][0]};
    const double w[3] = {mva * dj[0][1], mva * dj[1][1], mva * dj[2][1] + mvu};
    const double t[3] = {mvv * dv[0] + w[0], mvv * dv[1] + w[1], mvv * dv[2] + w[2]};
    h01 += dv[0] * Pair{t[0], t[1]} + w[0] * Pair{dv[0], dv[1]};
    h12 += dv[1] * Pair{t[1], t[2]} + w[1] * Pair{dv[1], dv[2]};
    h02_22 += Pair{dv[0], dv[2]} * t[2] + Pair{w[0], w[2]} * dv[2];
  }
  hess[0] = h01[0];
  hess[1] = h01[1];
  hess[2] = h02_22[0];
  hess[4] = h12[0];
  hess[5] = h12[1];
  hess[8] = h02_22[1];
  hess[3] = hess[1];
  hess[6] = hess[2];
  hess[7] = hess[5];
}

/// x_{i+1} = F(x, u) (f), ∂F/∂(V, a, u) (jac, row-major 2×3) and λᵀ∇²F over (V, a, u)
/// (hess, row-major 3×3, symmetric) for one RK4 step of length h: Rk4Sensitivities
/// followed by Rk4LagrangianHessian.
inline void Rk4Lagrangian(double drag_per_m, double lag_s, double h, double v, double a, double u,
                          double lam_v, double lam_a, double f[2], double jac[6], double hess[9]) {
  const Rk4Constants k = MakeRk4Constants(lag_s, h);
  Rk4Stash stash;
  Rk4Sensitivities(drag_per_m, k, v, a, u, f, jac, &stash);
  Rk4LagrangianHessian(k, stash, lam_v, lam_a, hess);
}

}  // namespace fasp::controller::internal
