// Available stopping distance (27)-(30): AEB, lead stopping distance by inverting the
// cumulative friction work (28), ACC (29), actuator-lag buffer (30).
#include "controller/stopping_distance.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "gp/friction_mixture.h"

namespace fasp::controller {

double AebAvailableDistance(double ego_m, double obstacle_m, double standstill_gap_m) {
  return (obstacle_m - ego_m) - standstill_gap_m;
}

double OcclusionHold(const SupervisorOptions& options, const StoppingRequirement& requirement) {
  if (options.occlusion && requirement.kind == StoppingRequirement::Kind::kLead)
    return requirement.lead_position_m;
  return gp::kNoHold;
}

double LeadFrictionAt(const SupervisorOptions& options, const gp::FrictionField& field, double s_m,
                      double ego_m, double hold_beyond_m) {
  return options.lead_friction == LeadFriction::kUpper ? field.Upper(s_m, ego_m, options.risk, hold_beyond_m)
                                                       : field.PosteriorMean(s_m, ego_m, hold_beyond_m);
}

namespace {
// m_lead(s) of (28) for many points at one (ego, hold): the posterior FrictionField's
// per-call functions would rebuild for every point (without observations) is built once,
// and the same expressions are evaluated on it, so every value is bit-identical to
// LeadFrictionAt's.
class LeadFrictionQuery {
 public:
  LeadFrictionQuery(const SupervisorOptions& options, const gp::FrictionField& field, double ego_m,
                    double hold_beyond_m)
      : field_(field),
        upper_(options.lead_friction == LeadFriction::kUpper),
        risk_(options.risk),
        hold_m_(hold_beyond_m),
        prior_only_(!field.conditioned()) {
    // The held prior's mean needs no posterior (FrictionField::PosteriorMean).
    if (upper_ || !prior_only_) post_.emplace(field, ego_m, hold_beyond_m);
  }
  double operator()(double s_m) {
    // The held prior is constant at and beyond the hold (PlanningPosterior::conditioned):
    // under occlusion the hold is the lead itself, so every grid point of the integration
    // has the value of the first one, computed once (same bits).
    if (prior_only_ && s_m >= hold_m_) {
      if (!have_held_) {
        held_ = Evaluate(s_m);
        have_held_ = true;
      }
      return held_;
    }
    return Evaluate(s_m);
  }

 private:
  double Evaluate(double s_m) const {
    if (upper_) return (*post_)->Upper(s_m, risk_);
    // FrictionField::PosteriorMean: the held prior mean when nothing conditions the prior.
    return prior_only_ ? field_.PriorMean(std::min(s_m, hold_m_)) : (*post_)->Mean(s_m);
  }

  const gp::FrictionField& field_;
  bool upper_;
  double risk_, hold_m_;
  bool prior_only_;
  std::optional<gp::PosteriorRef> post_;
  bool have_held_ = false;
  double held_ = 0.0;
};
}  // namespace

namespace {
// The same integration with a mixture's m_lead: its upper (1 − α)-quantile or its mean.
class MixtureLeadFriction {
 public:
  MixtureLeadFriction(const SupervisorOptions& options, const ClassMixtureView& mixture)
      : upper_(options.lead_friction == LeadFriction::kUpper), risk_(options.risk), mixture_(mixture) {}
  double operator()(double s_m) {
    components_.clear();
    for (std::size_t k = 0; k < mixture_.posteriors.size(); ++k) {
      const bool live = mixture_.weights[k] > 0.0;
      components_.push_back({mixture_.weights[k], live ? mixture_.posteriors[k].Mean(s_m) : 0.0,
                             live && upper_ ? mixture_.posteriors[k].Std(s_m) : 0.0});
    }
    return upper_ ? gp::MixtureQuantile(components_, 1.0 - risk_, 1e-12) : gp::MixtureMean(components_);
  }

 private:
  bool upper_;
  double risk_;
  const ClassMixtureView& mixture_;
  std::vector<gp::MixtureComponent> components_;
};

template <class LeadMu>
double IntegrateLeadStop(LeadMu& lead_mu, double lead_m, double required, double h, double max_distance_m) {
  const double g = gp::kGravity_mps2;
  double work = 0.0;
  double mu_prev = lead_mu(lead_m);
  for (int k = 1;; ++k) {
    const double x = k * h;
    if (x > max_distance_m) return max_distance_m;
    const double mu = lead_mu(lead_m + x);
    const double dw = 0.5 * g * (mu_prev + mu) * h;
    if (work + dw >= required && dw > 0.0) {
      return (x - h) + h * (required - work) / dw;  // linear interpolation of W
    }
    work += dw;
    mu_prev = mu;
  }
}
}  // namespace

double LeadStoppingDistance(const SupervisorOptions& options, const gp::FrictionField& field, double ego_m,
                            double lead_m, double lead_speed_mps, double hold_beyond_m, double max_distance_m,
                            const ClassMixtureView* mixture) {
  const double vf = options.target_speed_mps;
  if (lead_speed_mps <= vf) return 0.0;
  const double required = 0.5 * (lead_speed_mps * lead_speed_mps - vf * vf);  // [J/kg]
  const double h = options.lead_grid_step_m;
  if (mixture) {
    MixtureLeadFriction lead_mu(options, *mixture);
    return IntegrateLeadStop(lead_mu, lead_m, required, h, max_distance_m);
  }
  LeadFrictionQuery lead_mu(options, field, ego_m, hold_beyond_m);
  return IntegrateLeadStop(lead_mu, lead_m, required, h, max_distance_m);
}

double AccAvailableDistance(double ego_m, double lead_m, double lead_stopping_m, double standstill_gap_m) {
  return ((lead_m + lead_stopping_m) - ego_m) - standstill_gap_m;
}

double ActuatorBuffer(const SupervisorOptions& options, double speed_mps) {
  return options.actuator_buffer ? speed_mps * options.lag_s : 0.0;
}

AvailableDistance ComputeAvailableDistance(const SupervisorOptions& options, const gp::FrictionField& field,
                                           const EgoState& ego, const StoppingRequirement& requirement,
                                           const ClassMixtureView* mixture) {
  AvailableDistance d;
  switch (requirement.kind) {
    case StoppingRequirement::Kind::kConstantDistance:
      d.required_m = requirement.distance_m;
      break;
    case StoppingRequirement::Kind::kObstacle:
      d.required_m = AebAvailableDistance(ego.position_m, requirement.obstacle_m, options.standstill_gap_m);
      break;
    case StoppingRequirement::Kind::kLead: {
      const double hold = OcclusionHold(options, requirement);
      d.lead_stopping_m = LeadStoppingDistance(options, field, ego.position_m, requirement.lead_position_m,
                                               requirement.lead_speed_mps, hold, 5000.0, mixture);
      d.required_m = AccAvailableDistance(ego.position_m, requirement.lead_position_m, d.lead_stopping_m,
                                          options.standstill_gap_m);
      break;
    }
  }
  d.buffer_m = ActuatorBuffer(options, ego.speed_mps);
  d.effective_m = d.required_m - d.buffer_m;
  return d;
}

}  // namespace fasp::controller
