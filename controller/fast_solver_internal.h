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
  for (int j = 0; j < 4; ++j) {
    if (j == 0) {
      xv[0] = v;
      xa[0] = a;
      for (int m = 0; m < 3; ++m) {
        dvx[0][m] = m == 0 ? 1.0 : 0.0;
        dax[0][m] = m == 1 ? 1.0 : 0.0;
      }
    } else {
      xv[j] = v + c[j] * kv[j - 1];
      xa[j] = a + c[j] * ka[j - 1];
      for (int m = 0; m < 3; ++m) {
        dvx[j][m] = (m == 0 ? 1.0 : 0.0) + c[j] * dkv[j - 1][m];
        dax[j][m] = (m == 1 ? 1.0 : 0.0) + c[j] * dka[j - 1][m];
      }
    }
    SpatialRhs(drag_per_m, inv_lag, xv[j], xa[j], u, &kv[j], &ka[j]);
    const double iv = 1.0 / xv[j];
    fx[j][0] = -xa[j] * iv * iv - drag_per_m;     // ∂f_V/∂V
    fx[j][1] = iv;                                 // ∂f_V/∂a
    fx[j][2] = -inv_lag * (u - xa[j]) * iv * iv;  // ∂f_a/∂V
    fx[j][3] = -inv_lag * iv;                      // ∂f_a/∂a
    fu[j] = inv_lag * iv;                          // ∂f_a/∂u
    for (int m = 0; m < 3; ++m) {
      dkv[j][m] = fx[j][0] * dvx[j][m] + fx[j][1] * dax[j][m];
      dka[j][m] = fx[j][2] * dvx[j][m] + fx[j][3] * dax[j][m] + (m == 2 ? fu[j] : 0.0);
    }
  }
  // Same operation order as internal::Rk4 (rk4_internal.h): bit-identical values.
  const double w6 = h / 6.0;
  f[0] = v + w6 * (kv[0] + 2.0 * kv[1] + 2.0 * kv[2] + kv[3]);
  f[1] = a + w6 * (ka[0] + 2.0 * ka[1] + 2.0 * ka[2] + ka[3]);
  for (int m = 0; m < 3; ++m) {
    jac[m] = (m == 0 ? 1.0 : 0.0);
    jac[3 + m] = (m == 1 ? 1.0 : 0.0);
    for (int j = 0; j < 4; ++j) {
      jac[m] += wgt[j] * dkv[j][m];
      jac[3 + m] += wgt[j] * dka[j][m];
    }
  }
  // Adjoint weights β_j on k_j: β_3 = w_3 λ, β_j = w_j λ + c_{j+1} Df_x(ξ_{j+1})ᵀ β_{j+1}.
  double bv[4], ba[4];
  bv[3] = wgt[3] * lam_v;
  ba[3] = wgt[3] * lam_a;
  for (int j = 2; j >= 0; --j) {
    const double* d = fx[j + 1];
    bv[j] = wgt[j] * lam_v + c[j + 1] * (d[0] * bv[j + 1] + d[2] * ba[j + 1]);
    ba[j] = wgt[j] * lam_a + c[j + 1] * (d[1] * bv[j + 1] + d[3] * ba[j + 1]);
  }
  for (int k = 0; k < 9; ++k) hess[k] = 0.0;
  for (int j = 0; j < 4; ++j) {
    // M = β_V ∇²f_V + β_a ∇²f_a over (V_ξ, a_ξ, u); only the V row/column is nonzero.
    const double iv = 1.0 / xv[j];
    const double iv2 = iv * iv, iv3 = iv2 * iv;
    const double mvv = bv[j] * 2.0 * xa[j] * iv3 + ba[j] * 2.0 * inv_lag * (u - xa[j]) * iv3;
    const double mva = -bv[j] * iv2 + ba[j] * inv_lag * iv2;
    const double mvu = -ba[j] * inv_lag * iv2;
    // Dz_j = [∂V_j/∂z; ∂a_j/∂z; e_u]; H += Dzᵀ M Dz.
    for (int p = 0; p < 3; ++p) {
      const double zv_p = dvx[j][p], za_p = dax[j][p], zu_p = p == 2 ? 1.0 : 0.0;
      for (int q = p; q < 3; ++q) {
        const double zv_q = dvx[j][q], za_q = dax[j][q], zu_q = q == 2 ? 1.0 : 0.0;
        const double add = mvv * zv_p * zv_q + mva * (zv_p * za_q + za_p * zv_q) +
                           mvu * (zv_p * zu_q + zu_p * zv_q);
        hess[3 * p + q] += add;
      }
    }
  }
  hess[3] = hess[1];
  hess[6] = hess[2];
  hess[7] = hess[5];
}

}  // namespace fasp::controller::internal
