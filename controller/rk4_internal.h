// RK4 step of the spatial dynamics (6) with f from (3) (right side in
// controller/particle_model.h), written once as a template so the same code gives values
// (double) and exact first and second derivatives (Jet2, a second-order forward-mode dual
// number over the three stage inputs V, a_v, a_vd). Used by mpc_problem.cpp (Rk4Step) and
// by the NLP evaluator of the Ipopt backend.
#pragma once

#include "controller/particle_model.h"

namespace fasp::controller::internal {

/// Value, gradient and Hessian of a scalar function of three inputs (V, a_v, u).
/// Hessian stored as the lower triangle, row-major: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2).
struct Jet2 {
  double v = 0.0;
  double g[3] = {0.0, 0.0, 0.0};
  double h[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};

  static Jet2 Variable(double value, int index) {
    Jet2 j;
    j.v = value;
    j.g[index] = 1.0;
    return j;
  }
  static Jet2 Constant(double value) {
    Jet2 j;
    j.v = value;
    return j;
  }
};

inline Jet2 operator+(const Jet2& a, const Jet2& b) {
  Jet2 r;
  r.v = a.v + b.v;
  for (int k = 0; k < 3; ++k) r.g[k] = a.g[k] + b.g[k];
  for (int k = 0; k < 6; ++k) r.h[k] = a.h[k] + b.h[k];
  return r;
}
inline Jet2 operator-(const Jet2& a, const Jet2& b) {
  Jet2 r;
  r.v = a.v - b.v;
  for (int k = 0; k < 3; ++k) r.g[k] = a.g[k] - b.g[k];
  for (int k = 0; k < 6; ++k) r.h[k] = a.h[k] - b.h[k];
  return r;
}
inline Jet2 operator*(double s, const Jet2& a) {
  Jet2 r;
  r.v = s * a.v;
  for (int k = 0; k < 3; ++k) r.g[k] = s * a.g[k];
  for (int k = 0; k < 6; ++k) r.h[k] = s * a.h[k];
  return r;
}
inline Jet2 operator*(const Jet2& a, const Jet2& b) {
  Jet2 r;
  r.v = a.v * b.v;
  for (int k = 0; k < 3; ++k) r.g[k] = a.v * b.g[k] + b.v * a.g[k];
  int k = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j <= i; ++j, ++k) {
      r.h[k] = a.v * b.h[k] + b.v * a.h[k] + a.g[i] * b.g[j] + a.g[j] * b.g[i];
    }
  }
  return r;
}
/// 1/a: d = −1/a², dd = 2/a³.
inline Jet2 Reciprocal(const Jet2& a) {
  const double inv = 1.0 / a.v;
  const double d = -inv * inv;
  const double dd = -2.0 * d * inv;
  Jet2 r;
  r.v = inv;
  for (int k = 0; k < 3; ++k) r.g[k] = d * a.g[k];
  int k = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j <= i; ++j, ++k) r.h[k] = d * a.h[k] + dd * a.g[i] * a.g[j];
  }
  return r;
}

/// Classic RK4 over `h` with u held constant.
template <typename T>
inline void Rk4(double drag_per_m, double lag_s, double h, const T& v, const T& a, const T& u, T* v_next,
                T* a_next) {
  const double inv_lag = 1.0 / lag_s;
  T k1v, k1a, k2v, k2a, k3v, k3a, k4v, k4a;
  SpatialRhs(drag_per_m, inv_lag, v, a, u, &k1v, &k1a);
  SpatialRhs(drag_per_m, inv_lag, v + (0.5 * h) * k1v, a + (0.5 * h) * k1a, u, &k2v, &k2a);
  SpatialRhs(drag_per_m, inv_lag, v + (0.5 * h) * k2v, a + (0.5 * h) * k2a, u, &k3v, &k3a);
  SpatialRhs(drag_per_m, inv_lag, v + h * k3v, a + h * k3a, u, &k4v, &k4a);
  const double w = h / 6.0;
  *v_next = v + w * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  *a_next = a + w * (k1a + 2.0 * k2a + 2.0 * k3a + k4a);
}

}  // namespace fasp::controller::internal
