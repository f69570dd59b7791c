// The particle model (3) of the paper (§II-B), written once:
//     ṡ = V,   V̇ = a_v − k_d V|V|,   ȧ_v = (a_vd − a_v)/τ_av,
// its spatial form (6) dx/ds = f(x, u)/V for V > 0, and one classic RK4 step of each:
//  * in time (ParticleRk4Step): the lead vehicle of §X (sim/plant/lead_vehicle.cpp) and the
//    closed loops on the MPC's own prediction model in tests and benches;
//  * in space (internal::SpatialRhs, the right side of (6), used by the RK4 of the
//    MPC's dynamics (40b) in rk4_internal.h and by the fast backend's derivatives in
//    fast_solver_internal.h, so both backends integrate the same expressions).
// In (6) the drag term k_d V|V| / V is written k_d V (V > 0 is the spatial model's domain).
#pragma once

#include <cmath>

namespace fasp::controller {

/// State of (3): position s [m], speed V [m/s], tangential acceleration a_v [m/s²].
struct ParticleState {
  double position_m = 0.0;
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
};

/// V̇ of (3) [m/s²].
inline double ParticleSpeedRate(double drag_per_m, double speed_mps, double accel_mps2) {
  return accel_mps2 - drag_per_m * speed_mps * std::abs(speed_mps);
}

/// ȧ_v of (3) for demand u = a_vd [m/s³]; inv_lag = 1/τ_av.
inline double ParticleAccelRate(double inv_lag, double accel_mps2, double demand_mps2) {
  return (demand_mps2 - accel_mps2) * inv_lag;
}

/// One classic RK4 step of (3) in time over h [s]. The demand of the first stage is
/// `demand0`; the later stages read `demand(s)` at their stage positions, so a demand
/// that depends on the road (a lead braking at its friction limit, §X) keeps the step
/// 4th order. The speed is not clamped: a caller that must not reverse clamps it.
template <typename Demand>
inline ParticleState ParticleRk4Step(double drag_per_m, double lag_s, double h, const ParticleState& x,
                                     double demand0, Demand&& demand) {
  const double inv_tau = 1.0 / lag_s;
  const double s0 = x.position_m, v0 = x.speed_mps, a0 = x.accel_mps2;
  const double k1s = v0, k1v = ParticleSpeedRate(drag_per_m, v0, a0),
               k1a = ParticleAccelRate(inv_tau, a0, demand0);
  const double s1 = s0 + 0.5 * h * k1s, v1 = v0 + 0.5 * h * k1v, a1 = a0 + 0.5 * h * k1a;
  const double k2s = v1, k2v = ParticleSpeedRate(drag_per_m, v1, a1),
               k2a = ParticleAccelRate(inv_tau, a1, demand(s1));
  const double s2 = s0 + 0.5 * h * k2s, v2 = v0 + 0.5 * h * k2v, a2 = a0 + 0.5 * h * k2a;
  const double k3s = v2, k3v = ParticleSpeedRate(drag_per_m, v2, a2),
               k3a = ParticleAccelRate(inv_tau, a2, demand(s2));
  const double s3 = s0 + h * k3s, v3 = v0 + h * k3v, a3 = a0 + h * k3a;
  const double k4s = v3, k4v = ParticleSpeedRate(drag_per_m, v3, a3),
               k4a = ParticleAccelRate(inv_tau, a3, demand(s3));
  ParticleState next;
  next.position_m = s0 + h / 6.0 * (k1s + 2.0 * k2s + 2.0 * k3s + k4s);
  next.speed_mps = v0 + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  next.accel_mps2 = a0 + h / 6.0 * (k1a + 2.0 * k2a + 2.0 * k3a + k4a);
  return next;
}

/// One RK4 step of (3) in time with the demand held over the step.
inline ParticleState ParticleRk4Step(double drag_per_m, double lag_s, double h, const ParticleState& x,
                                     double demand_mps2) {
  return ParticleRk4Step(drag_per_m, lag_s, h, x, demand_mps2, [demand_mps2](double) { return demand_mps2; });
}

namespace internal {

inline double Reciprocal(double a) {
  return 1.0 / a;
}

/// Right side of (6), (3) divided by V: dV/ds = a/V − k_d V, da/ds = (u − a)/(τ_av V);
/// inv_lag = 1/τ_av. A template so that the same expressions give values (double) and
/// exact derivatives (rk4_internal.h's Jet2, whose Reciprocal is found by ADL).
template <typename T>
inline void SpatialRhs(double drag_per_m, double inv_lag, const T& v, const T& a, const T& u, T* dv, T* da) {
  const T inv_v = Reciprocal(v);
  *dv = a * inv_v - drag_per_m * v;
  *da = inv_lag * ((u - a) * inv_v);
}

}  // namespace internal
}  // namespace fasp::controller
