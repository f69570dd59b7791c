// Tail chance constraint at the end of the horizon (31)-(34): the tail interval
// [s + S, s + S*_eff], its friction-work mean and standard deviation from the GP posterior
// (camera confidence from the ego, occlusion hold), and the right side of the terminal
// bound (32) V_S² <= V_f² + 2 (m_W,tail − z_{1−α} σ_W,tail).
#pragma once

#include "controller/supervisor.h"
#include "gp/friction_field.h"

namespace fasp::controller {

/// W_q = m_W − z_{1−risk} σ_W, the (1 − risk) lower quantile of the friction work, the left
/// side of (25) [J/kg].
double WorkQuantile(const gp::WorkStats& work, double risk);

/// Right side of (32)/(26): V_f² + 2 (m_W − z_{1−risk} σ_W) [m²/s²].
double TerminalSpeedSqBound(const gp::WorkStats& work, double target_speed_mps, double risk);

/// (31)-(34) for an ego at ego_m: active only when available_m > horizon_m. The work is
/// field.Work(ego + S, ego + S*_eff, ego, hold_beyond_m); terminal_speed_sq_bound is the
/// right side of (32), terminal_speed_bound_mps its square root (NaN when negative).
TailStats ComputeTail(const gp::FrictionField& field, double ego_m, double horizon_m, double available_m,
                      double target_speed_mps, double risk, double hold_beyond_m);

}  // namespace fasp::controller
