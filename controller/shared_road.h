// ACC over a shared road (acc.lead_friction = "shared_road", docs/acc_shared_road.md): the
// lead and the ego brake on the same road, so with both at the friction limit the kinetic
// energy per mass of the two cars differs by the same amount at every position, and the
// friction under the lead's braking cancels. Only the friction under the gap decides:
//
//   F = W(a, s_L) − W(x̂_L − Δd_min, x̂_L) >= ½ (V_a² − V_L²),                  (S1)
//
// W(p, q) = g ∫_p^q μ (signed: −W(q, p) when q < p), a the point where the ego starts to
// brake at the friction limit with speed V_a, (s_L, V_L) the lead now and x̂_L its stop
// point predicted with the posterior mean. F is a linear functional of the GP (22)-(23),
// hence Gaussian, and (24)-(26) give the one-sided chance constraint
//
//   V_a² <= V_L² + 2 (m_F − z_{1−α} σ_F).                                        (S2)
//
// In the MPC, a = s + S (the end of the horizon) and (S2) replaces the tail bound (32); the
// actuator buffer (30), when on, moves the lead's end of the gap back by ΔS_act.
#pragma once

#include "controller/supervisor.h"
#include "gp/friction_field.h"

namespace fasp::controller {

/// The Gaussian gap functional F of (S1) and its parts [J/kg].
struct GapFunctional {
  gp::WorkStats gap;                   // W(a, s_L) (signed mean; std of the unsigned interval)
  gp::WorkStats window;                // W(x̂_L − Δd, x̂_L)
  double covariance_J2_per_kg2 = 0.0;  // Cov(W(a, s_L), W(x̂_L − Δd, x̂_L))
  gp::WorkStats total;                 // F = gap − window
};

/// F of (S1) from the posterior at (ego_m, hold): a = from_m, gap end lead_m, window
/// [stop_m − window_m, stop_m]. Var F = Var(gap) + Var(window) − 2 Cov, the covariance of
/// two intervals from four interval variances, Cov(X_b − X_a, X_d − X_c) =
/// ½ [V(a, d) + V(b, c) − V(a, c) − V(b, d)] with V(p, q) = Var W over [min, max] (any order
/// of the end points). window_m = 0 gives F = W(a, s_L).
GapFunctional SharedRoadGapWork(const gp::FrictionField& field, double ego_m, double from_m, double lead_m,
                                double stop_m, double window_m, double hold_beyond_m);

/// The tail of an ACC update under "shared_road": a = s + S, gap end s_L − ΔS_act, window
/// at the lead's predicted stop lead_stop_m = s_L + S_lead (posterior mean) of width Δd_min;
/// terminal_speed_sq_bound is the right side of (S2), work the moments of F. Active always
/// (a negative gap, s_L − ΔS_act < s + S, enters with its sign: the ego must then be
/// slower at s + S than the lead will be there).
TailStats ComputeSharedRoadTail(const SupervisorOptions& options, const gp::FrictionField& field,
                                double ego_m, double lead_m, double lead_speed_mps, double lead_stop_m,
                                double buffer_m, double hold_beyond_m);

}  // namespace fasp::controller
