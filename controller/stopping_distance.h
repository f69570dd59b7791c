// Available stopping distance S* (§VII-A, B): AEB (27), the lead vehicle's stopping
// distance by inverting its cumulative friction work (28), ACC (29), and the
// actuator-lag buffer (30).
#pragma once

#include <span>

#include "controller/supervisor.h"
#include "gp/friction_field.h"

namespace fasp::controller {

/// The classes of a mixture prior at one (ego, hold) (PriorModel::kMixture,
/// docs/misclassification.md): each class's posterior and its probability. Under it m_lead of
/// (28) is the mixture's upper (1 − α)-quantile (kUpper) or its mean (kMean, kSharedRoad).
struct ClassMixtureView {
  std::span<const gp::PlanningPosterior> posteriors;
  std::span<const double> weights;
};

/// (27): S*_AEB = (s_obs − s) − Δd_min [m].
double AebAvailableDistance(double ego_m, double obstacle_m, double standstill_gap_m);

/// Occlusion hold position (§X-A): the lead position when `occlusion` and a lead exists,
/// else gp::kNoHold.
double OcclusionHold(const SupervisorOptions& options, const StoppingRequirement& requirement);

/// m_lead(s) (28): GP upper bound (38) or posterior mean at risk options.risk, camera from
/// the ego, friction held beyond `hold_beyond_m` (occlusion).
double LeadFrictionAt(const SupervisorOptions& options, const gp::FrictionField& field, double s_m,
                      double ego_m, double hold_beyond_m);

/// (28): the distance S_lead over which the lead slows from lead_speed to V_f, braking
/// at g m_lead. W(x) = g ∫_{s_lead}^{s_lead+x} m_lead is accumulated with the trapezoid
/// rule on a grid of options.lead_grid_step_m and the crossing W = (V_L² − V_f²)/2 is
/// linearly interpolated between grid points. 0 when V_L <= V_f. If the crossing is not
/// reached within `max_distance_m` (m_lead ≈ 0), returns max_distance_m.
/// With `mixture` (posteriors at ego_m and hold_beyond_m), m_lead is the mixture's.
double LeadStoppingDistance(const SupervisorOptions& options, const gp::FrictionField& field, double ego_m,
                            double lead_m, double lead_speed_mps, double hold_beyond_m,
                            double max_distance_m = 5000.0, const ClassMixtureView* mixture = nullptr);

/// (29): S*_ACC = ((s_lead + S_lead) − s) − Δd_min [m].
double AccAvailableDistance(double ego_m, double lead_m, double lead_stopping_m, double standstill_gap_m);

/// (30): ΔS_act = V τ_av when options.actuator_buffer, else 0 [m].
double ActuatorBuffer(const SupervisorOptions& options, double speed_mps);

struct AvailableDistance {
  double required_m = 0.0;       // S* (27)/(29) or the given constant
  double lead_stopping_m = 0.0;  // S_lead (28), ACC only
  double buffer_m = 0.0;         // ΔS_act (30)
  double effective_m = 0.0;      // S*_eff = S* − ΔS_act (30)
};

/// S* and S*_eff for one control update.
/// With `mixture`, S_lead (28) from the mixture's m_lead.
AvailableDistance ComputeAvailableDistance(const SupervisorOptions& options, const gp::FrictionField& field,
                                           const EgoState& ego, const StoppingRequirement& requirement,
                                           const ClassMixtureView* mixture = nullptr);

}  // namespace fasp::controller
