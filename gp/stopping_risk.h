// Stopping risk and safe speed from the work–energy chance constraint (19)-(26).
#pragma once

#include <optional>

#include "gp/friction_field.h"

namespace fasp::gp {

/// P(V(L) > V_f) = Φ((K_req − m_W)/σ_W), K_req = (V0² − Vf²)/2 (19)-(25).
/// σ_W = 0 gives 0 or 1. V0 <= Vf gives 0.
double StoppingRisk(const WorkStats& work, double speed_mps, double target_speed_mps);

/// Largest V0 with V0² <= Vf² + 2(m_W − z_{1−ε} σ_W) (26); nullopt ("infeasible")
/// when the right side is <= Vf².
std::optional<double> MaxSafeSpeed(const WorkStats& work, double target_speed_mps, double risk);

}  // namespace fasp::gp
