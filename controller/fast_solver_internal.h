// Internals of the fast MPC backend that need tests (tests/controller/fast_solver_test.cpp).
//
// * Rk4Lagrangian: one RK4 step over δs of (6) with f from (3) (paper §IV; right side
//   internal::SpatialRhs of controller/particle_model.h, the same expressions as the
//   RK4 of rk4_internal.h), its Jacobian and the λ-weighted Hessian λᵀ∇²F over (V, a, u),
//   by forward sensitivities through the four stages and an adjoint sweep for the second
//   derivatives (hand-derived; checked against the jets of rk4_internal.h in the tests).
// The closed-loop problem sequences that compare backends are test support
// (tests/support/problem_sequences.h), not production code.
#pragma once

#include "controller/particle_model.h"

namespace fasp::controller::internal {

/// x_{i+1} = F(x, u) (f), ∂F/∂(V, a, u) (jac, row-major 2×3) and λᵀ∇²F over (V, a, u)
/// (hess, row-major 3×3, symmetric) for one RK4 step of length h.
inline void Rk4Lagrangian(double drag_per_m, double lag_s, double h, double v, double a,
                          double u, double lam_v, double lam_a, double f[2], double jac[6],
                          double hess[9]) {
  const double inv_lag = 1.0 / lag_s;
  const double c[4] = {0.0, 0.5 * h, 0.5 * h, h};
  const double wgt[4] = {h / 6.0, h / 3.0, h / 3.0, h / 6.0};
  // Stage points ξ_j = (V_j, a_j) and their derivatives D_j (2×3) wrt (V, a, u).
  double xv[4], xa[4];
  double dvx[4][3], dax[4][3];  // ∂V_j/∂z, ∂a_j/∂z
  double fx[4][4];              // Df_x(ξ_j) = [f_V,V f_V,a; f_a,V f_a,a]
  double fu[4];                 // ∂f_a/∂u
  double kv[4], ka[4], dkv[4][3], dka[4][3];
  double inv_v[4];              // 1/V_j
  // Stage 0 at (V, a): D_0 = [e_V; e_a]. The loops have fixed trip counts and are unrolled
  // completely (GCC -O3 left the stage loop rolled); with the factored Hessian below this
  // function takes ~21 % fewer instructions (callgrind) than before.
  xv[0] = v;
  xa[0] = a;
#pragma GCC unroll 3
  for (int m = 0; m < 3; ++m) {
    dvx[0][m] = m == 0 ? 1.0 : 0.0;
    dax[0][m] = m == 1 ? 1.0 : 0.0;
  }
#pragma GCC unroll 4
  for (int j = 0; j < 4; ++j) {
    if (j > 0) {
      xv[j] = v + c[j] * kv[j - 1];
      xa[j] = a + c[j] * ka[j - 1];
#pragma GCC unroll 3
      for (int m = 0; m < 3; ++m) {
        dvx[j][m] = (m == 0 ? 1.0 : 0.0) + c[j] * dkv[j - 1][m];
        dax[j][m] = (m == 1 ? 1.0 : 0.0) + c[j] * dka[j - 1][m];
      }
    }
    SpatialRhs(drag_per_m, inv_lag, xv[j], xa[j], u, &kv[j], &ka[j]);
    const double iv = 1.0 / xv[j];
    inv_v[j] = iv;
    fx[j][0] = -xa[j] * iv * iv - drag_per_m;     // ∂f_V/∂V
    fx[j][1] = iv;                                 // ∂f_V/∂a
    fx[j][2] = -inv_lag * (u - xa[j]) * iv * iv;  // ∂f_a/∂V
    fx[j][3] = -inv_lag * iv;                      // ∂f_a/∂a
    fu[j] = inv_lag * iv;                          // ∂f_a/∂u
#pragma GCC unroll 3
    for (int m = 0; m < 3; ++m) {
      dkv[j][m] = fx[j][0] * dvx[j][m] + fx[j][1] * dax[j][m];
      dka[j][m] = fx[j][2] * dvx[j][m] + fx[j][3] * dax[j][m] + (m == 2 ? fu[j] : 0.0);
    }
  }
  // Same operation order as internal::Rk4 (rk4_internal.h): bit-identical values.
  const double w6 = h / 6.0;
  f[0] = v + w6 * (kv[0] + 2.0 * kv[1] + 2.0 * kv[2] + kv[3]);
  f[1] = a + w6 * (ka[0] + 2.0 * ka[1] + 2.0 * ka[2] + ka[3]);
#pragma GCC unroll 9
  for (int m = 0; m < 3; ++m) {
    jac[m] = (m == 0 ? 1.0 : 0.0);
    jac[3 + m] = (m == 1 ? 1.0 : 0.0);
#pragma GCC unroll 9
    for (int j = 0; j < 4; ++j) {
      jac[m] += wgt[j] * dkv[j][m];
      jac[3 + m] += wgt[j] * dka[j][m];
    }
  }
  // Adjoint weights β_j on k_j: β_3 = w_3 λ, β_j = w_j λ + c_{j+1} Df_x(ξ_{j+1})ᵀ β_{j+1}.
  double bv[4], ba[4];
  bv[3] = wgt[3] * lam_v;
  ba[3] = wgt[3] * lam_a;
#pragma GCC unroll 9
  for (int j = 2; j >= 0; --j) {
    const double* d = fx[j + 1];
    bv[j] = wgt[j] * lam_v + c[j + 1] * (d[0] * bv[j + 1] + d[2] * ba[j + 1]);
    ba[j] = wgt[j] * lam_a + c[j + 1] * (d[1] * bv[j + 1] + d[3] * ba[j + 1]);
  }
  for (int k = 0; k < 9; ++k) hess[k] = 0.0;
#pragma GCC unroll 4
  for (int j = 0; j < 4; ++j) {
    // M = β_V ∇²f_V + β_a ∇²f_a over (V_ξ, a_ξ, u); only the V row/column is nonzero:
    // M = [m_vv m_va m_vu; m_va 0 0; m_vu 0 0]. With Dz_j = [d_V; d_a; e_u] (rows
    // ∂V_j/∂z, ∂a_j/∂z, e_u): Dzᵀ M Dz = d_V tᵀ + w d_Vᵀ, w = m_va d_a + m_vu e_u,
    // t = m_vv d_V + w.
    const double iv = inv_v[j];
    const double iv2 = iv * iv, iv3 = iv2 * iv;
    const double mvv = bv[j] * 2.0 * xa[j] * iv3 + ba[j] * 2.0 * inv_lag * (u - xa[j]) * iv3;
    const double mva = -bv[j] * iv2 + ba[j] * inv_lag * iv2;
    const double mvu = -ba[j] * inv_lag * iv2;
    const double* dv = dvx[j];
    const double w[3] = {mva * dax[j][0], mva * dax[j][1], mva * dax[j][2] + mvu};
    const double t[3] = {mvv * dv[0] + w[0], mvv * dv[1] + w[1], mvv * dv[2] + w[2]};
#pragma GCC unroll 3
    for (int p = 0; p < 3; ++p)
#pragma GCC unroll 3
      for (int q = p; q < 3; ++q) hess[3 * p + q] += dv[p] * t[q] + w[p] * dv[q];
  }
  hess[3] = hess[1];
  hess[6] = hess[2];
  hess[7] = hess[5];
}

}  // namespace fasp::controller::internal
