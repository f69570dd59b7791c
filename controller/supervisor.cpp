// Supervisory logic (§VII-D-2): per control update builds MpcProblem (40) from the
// scenario options, the ego/lead state and the GP friction field — references, S*_eff
// (27)-(30), tail bound (31)-(34) or in-horizon stop — solves it and falls back to
// deterministic full braking when S*_eff < 10 m or the solver fails. See supervisor.h.
#include "controller/supervisor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "controller/shared_road.h"
#include "controller/stopping_distance.h"
#include "controller/tail_constraint.h"
#include "gp/friction_mixture.h"
#include "gp/normal.h"

namespace fasp::controller {
namespace {

[[noreturn]] void Bad(const std::string& field, double value, const std::string& range) {
  std::ostringstream os;
  os << "SupervisorOptions." << field << " = " << value << " is invalid (allowed: " << range << ")";
  throw std::invalid_argument(os.str());
}

bool Finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

}  // namespace

std::string_view ToString(BrakingModel model) {
  switch (model) {
    case BrakingModel::kPaper:
      return "paper";
    case BrakingModel::kAbs:
      return "abs";
    case BrakingModel::kPointwiseTail:
      return "pointwise_tail";
    case BrakingModel::kPointwiseTailAbs:
      return "pointwise_tail_abs";
    case BrakingModel::kWholeStop:
      return "whole_stop";
    case BrakingModel::kAbsTight:
      return "abs_tight";
    case BrakingModel::kAbsFull:
      return "abs_full";
    case BrakingModel::kFullStop:
      return "full_stop";
  }
  return "paper";
}

bool ParseBrakingModel(std::string_view name, BrakingModel* model) {
  for (BrakingModel m : kBrakingModels) {
    if (ToString(m) == name) {
      *model = m;
      return true;
    }
  }
  return false;
}

std::string_view ToString(ControlMode mode) {
  switch (mode) {
    case ControlMode::kTail:
      return "tail";
    case ControlMode::kInHorizonStop:
      return "in_horizon_stop";
    case ControlMode::kFullBraking:
      return "full_braking";
  }
  return "tail";
}

void SupervisorOptions::Validate() const {
  if (!(risk > 0.0 && risk < 1.0)) Bad("risk", risk, "(0, 1)");
  if (!(horizon_m > 0.0)) Bad("horizon_m", horizon_m, "> 0");
  if (intervals < 2) Bad("intervals", intervals, ">= 2");
  if (!(target_speed_mps > 0.0)) Bad("target_speed_mps", target_speed_mps, "> 0");
  if (!(ref_speed_mps > 0.0)) Bad("ref_speed_mps", ref_speed_mps, "> 0");
  if (!(max_speed_offset_mps > 0.0)) Bad("max_speed_offset_mps", max_speed_offset_mps, "> 0");
  if (!(min_speed_mps > 0.0 && min_speed_mps < target_speed_mps))
    Bad("min_speed_mps", min_speed_mps, "(0, target_speed_mps)");
  if (!(comfort_accel_mps2 > 0.0)) Bad("comfort_accel_mps2", comfort_accel_mps2, "> 0");
  if (!(weights.speed >= 0.0)) Bad("weights.speed", weights.speed, ">= 0");
  if (!(weights.input >= 0.0)) Bad("weights.input", weights.input, ">= 0");
  if (!(weights.slack >= 0.0)) Bad("weights.slack", weights.slack, ">= 0");
  if (!(weights.jerk >= 0.0)) Bad("weights.jerk", weights.jerk, ">= 0");
  if (!(lag_s > 0.0)) Bad("lag_s", lag_s, "> 0");
  if (!(drag_per_m >= 0.0)) Bad("drag_per_m", drag_per_m, ">= 0");
  if (!(full_braking_below_m >= 0.0)) Bad("full_braking_below_m", full_braking_below_m, ">= 0");
  if (!(standstill_gap_m >= 0.0)) Bad("standstill_gap_m", standstill_gap_m, ">= 0");
  if (!(lead_grid_step_m > 0.0)) Bad("lead_grid_step_m", lead_grid_step_m, "> 0");
  if (!(abs_demand_mps2 > 0.0) || !std::isfinite(abs_demand_mps2))
    Bad("abs_demand_mps2", abs_demand_mps2, "(0, inf)");
  if (!(control_period_s > 0.0) || !std::isfinite(control_period_s))
    Bad("control_period_s", control_period_s, "(0, inf)");
}

double StopLagLoss(double speed_mps, double accel_mps2, double limit_mps2, double demand_mps2, double lag_s) {
  const double d0 = -accel_mps2;
  const double v = std::max(0.0, speed_mps);
  if (limit_mps2 >= demand_mps2) return v * lag_s * std::max(0.0, demand_mps2 - d0);
  if (d0 >= limit_mps2) return 0.0;
  const double t_star = lag_s * std::log((demand_mps2 - d0) / (demand_mps2 - limit_mps2));
  return v * ((limit_mps2 - demand_mps2) * t_star + lag_s * (limit_mps2 - d0));
}

std::string_view ToString(PriorModel model) {
  return model == PriorModel::kMixture ? "mixture" : "stated";
}

void ConfigureProblem(const SupervisorOptions& o, MpcProblem* p) {
  p->Resize(o.intervals);
  p->step_m = o.horizon_m / o.intervals;
  p->gravity_mps2 = gp::kGravity_mps2;
  p->drag_per_m = o.drag_per_m;
  p->lag_s = o.lag_s;
  p->comfort_accel_mps2 = o.comfort_accel_mps2;
  p->min_speed_mps = o.min_speed_mps;
  p->weights = o.weights;
  for (int i = 0; i <= o.intervals; ++i) {
    p->ref_speed_mps[i] = o.ref_speed_mps;
    p->max_speed_mps[i] = o.ref_speed_mps + o.max_speed_offset_mps;
  }
}

Supervisor::Supervisor(SupervisorOptions options, const gp::FrictionField& field,
                       std::unique_ptr<MpcSolver> solver)
    : options_(std::move(options)), field_(&field), solver_(std::move(solver)) {
  options_.Validate();
  if (!solver_) throw std::invalid_argument("Supervisor: solver is null");
  ConfigureProblem(options_, &problem_);
  const auto n = static_cast<std::size_t>(options_.intervals);
  for (MpcSolution* s : {&solution_, &warm_, &last_good_}) {
    s->speed_mps.reserve(n + 1);
    s->accel_mps2.reserve(n + 1);
    s->command_mps2.reserve(n);
    s->slack.reserve(n);
  }
}

Supervisor::~Supervisor() = default;

void Supervisor::Reset() {
  have_warm_ = false;
  abs_latched_ = false;
  output_ = ControlOutput{};
}

bool BrakesAtFrictionLimit(BrakingModel model) {
  return model == BrakingModel::kAbs || model == BrakingModel::kPointwiseTailAbs ||
         model == BrakingModel::kWholeStop || model == BrakingModel::kAbsTight ||
         model == BrakingModel::kAbsFull || model == BrakingModel::kFullStop;
}

bool Supervisor::UsesAbs() const {
  return BrakesAtFrictionLimit(options_.braking_model);
}

bool Supervisor::StopConstraintTight(const EgoState& ego, double available_m, double hold) const {
  const SupervisorOptions& o = options_;
  // One control period ahead at the present a_v (drag neglected: it would only lower V').
  const double t = o.control_period_s;
  const double a = ego.accel_mps2;
  const double v_next = std::max(0.0, ego.speed_mps + a * t);
  const double moved = std::max(0.0, ego.speed_mps * t + 0.5 * a * t * t);
  const double remaining = available_m - moved;
  if (!(remaining > 0.0)) return true;
  const double to_m = ego.position_m + available_m;
  // W_q over what is left of the stop (22)-(25), as the planner sees it from the ego now.
  const double quantile = WorkQuantile(ego.position_m, ego.position_m + moved, to_m, hold);
  const double limit = quantile / remaining;  // mean deceleration of the α-quantile road
  const double available = std::min(quantile, o.abs_demand_mps2 * remaining);
  const double need = 0.5 * (v_next * v_next - o.target_speed_mps * o.target_speed_mps) +
                      StopLagLoss(v_next, a, limit, o.abs_demand_mps2, o.lag_s);
  return need >= available;
}

double Supervisor::WorkQuantile(double ego_m, double from_m, double to_m, double hold) const {
  if (!(to_m > from_m)) return 0.0;
  if (mixture_) return MixtureWorkQuantile(from_m, to_m, nullptr);
  return controller::WorkQuantile(field_->Work(from_m, to_m, ego_m, hold), options_.risk);
}

void Supervisor::SetClasses(std::vector<const gp::FrictionField*> fields, std::vector<double> weights) {
  if (fields.size() != weights.size()) throw std::invalid_argument("Supervisor::SetClasses: sizes differ");
  class_fields_ = std::move(fields);
  SetClassWeights(std::move(weights));
}

void Supervisor::SetClassWeights(std::vector<double> weights) {
  if (weights.size() != class_fields_.size())
    throw std::invalid_argument("Supervisor::SetClassWeights: sizes differ");
  int live = 0;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    if (!(weights[k] >= 0.0) || !std::isfinite(weights[k])) {
      throw std::invalid_argument("Supervisor::SetClassWeights: weight " + std::to_string(k) + " = " +
                                  std::to_string(weights[k]) + " must be finite and >= 0");
    }
    live += weights[k] > 0.0;
  }
  // The stated class alone is the stated planner; any other class with weight (one alone
  // too, when the observations have ruled the stated class out) needs the classes' quantiles.
  const bool stated_only = live == 1 && !weights.empty() && weights[0] > 0.0;
  class_weights_ = std::move(weights);
  mixture_ = options_.prior_model == PriorModel::kMixture && live >= 1 && !stated_only;
}

void Supervisor::PrepareClasses(double ego_m, double hold) {
  class_posteriors_.clear();
  if (!mixture_) return;
  for (std::size_t k = 0; k < class_fields_.size(); ++k) {
    // Class 0 is the stated class: the field SetField gives (conditioned under estimation).
    const gp::FrictionField& f = k == 0 ? *field_ : *class_fields_[k];
    class_posteriors_.emplace_back(f, ego_m, hold);
  }
}

double Supervisor::MixtureWorkQuantile(double from_m, double to_m, std::vector<gp::WorkStats>* works) const {
  mixture_scratch_.clear();
  if (works) works->clear();
  for (std::size_t k = 0; k < class_posteriors_.size(); ++k) {
    const gp::WorkStats w =
        class_weights_[k] > 0.0 ? class_posteriors_[k].Work(from_m, to_m) : gp::WorkStats{};
    if (works) works->push_back(w);
    mixture_scratch_.push_back({class_weights_[k], w.mean_J_per_kg, w.std_J_per_kg});
  }
  return gp::MixtureQuantile(mixture_scratch_, options_.risk, kWorkTolerance_J_per_kg);
}

double Supervisor::MixtureLower(double s_m) const {
  mixture_scratch_.clear();
  for (std::size_t k = 0; k < class_posteriors_.size(); ++k) {
    const bool live = class_weights_[k] > 0.0;
    mixture_scratch_.push_back({class_weights_[k], live ? class_posteriors_[k].Mean(s_m) : 0.0,
                                live ? class_posteriors_[k].Std(s_m) : 0.0});
  }
  return gp::MixtureQuantile(mixture_scratch_, options_.risk, kFrictionTolerance);
}

double Supervisor::FullStopSpeedLimit(double ego_m, double from_m, double to_m, double speed_cap_mps,
                                      double hold, gp::WorkStats* work) const {
  const SupervisorOptions& o = options_;
  if (!(to_m > from_m)) return 0.0;
  if (mixture_) return MixtureFullStopSpeedLimit(from_m, to_m, speed_cap_mps, work);
  const gp::WorkStats whole = field_->Work(from_m, to_m, ego_m, hold);
  if (work) *work = whole;
  const double quantile = controller::WorkQuantile(whole, o.risk);
  const double ramp_m = StopRampLength(quantile, from_m, to_m, speed_cap_mps);
  // The deceleration there on the design point of (25), the road whose work is exactly W_q:
  // E[W_ramp | W = W_q] = m_ramp − z Cov(W_ramp, W) / σ_W, with the covariance from the
  // variances of the stop, its first ramp_m metres and the rest (the two add up to the stop).
  double limit = std::clamp(quantile / (to_m - from_m), 0.0, o.abs_demand_mps2);
  if (ramp_m > 0.0 && whole.std_J_per_kg > 0.0) {
    const gp::WorkStats ramp = field_->Work(from_m, from_m + ramp_m, ego_m, hold);
    const gp::WorkStats rest = field_->Work(from_m + ramp_m, to_m, ego_m, hold);
    const double cov = 0.5 * (whole.std_J_per_kg * whole.std_J_per_kg +
                              ramp.std_J_per_kg * ramp.std_J_per_kg - rest.std_J_per_kg * rest.std_J_per_kg);
    const double z = (whole.mean_J_per_kg - quantile) / whole.std_J_per_kg;
    limit = std::clamp((ramp.mean_J_per_kg - z * cov / whole.std_J_per_kg) / ramp_m, 0.0, o.abs_demand_mps2);
  }
  return FullStopSpeedFor(quantile, limit);
}

double Supervisor::StopRampLength(double quantile, double from_m, double to_m, double speed_cap_mps) const {
  const SupervisorOptions& o = options_;
  const double d0 = -o.comfort_accel_mps2;
  // Where the losses happen: the first metres of the stop, driven before the stop is noticed
  // (T) and while the deceleration rises to the limit (t*, at the stop's mean deceleration
  // d_q of the α-quantile road), at most at the node's speed cap.
  const double d_q = std::clamp(quantile / (to_m - from_m), 0.0, o.abs_demand_mps2);
  const double rise_s = d_q < o.abs_demand_mps2
                            ? o.lag_s * std::log((o.abs_demand_mps2 - d0) / (o.abs_demand_mps2 - d_q))
                            : 0.0;
  return std::min(to_m - from_m, speed_cap_mps * (o.control_period_s + rise_s));
}

double Supervisor::FullStopSpeedFor(double quantile, double limit) const {
  const SupervisorOptions& o = options_;
  // Both losses are V times a coefficient: the lag's (StopLagLoss) and the road driven
  // during the control period before the stop is noticed, V T at that deceleration.
  const double c =
      StopLagLoss(1.0, o.comfort_accel_mps2, limit, o.abs_demand_mps2, o.lag_s) + o.control_period_s * limit;
  const double disc = c * c + 2.0 * quantile + o.target_speed_mps * o.target_speed_mps;
  if (!(disc >= 0.0)) return 0.0;
  return std::max(0.0, std::sqrt(disc) - c);
}

double Supervisor::MixtureFullStopSpeedLimit(double from_m, double to_m, double speed_cap_mps,
                                             gp::WorkStats* work) const {
  const SupervisorOptions& o = options_;
  std::vector<gp::WorkStats> whole;
  const double quantile = MixtureWorkQuantile(from_m, to_m, &whole);
  if (work) *work = whole[0];
  const double ramp_m = StopRampLength(quantile, from_m, to_m, speed_cap_mps);
  // The design point under a mixture: the road whose stop work is exactly K = W_q lies in
  // some class; within class k it is E[W_ramp | W = K] = m_ramp,k + (K − m_k) Cov_k / σ_k².
  // The loss coefficient grows with the deceleration, so the largest design-point
  // deceleration among the classes that carry the tail at K (at least kTailShare of
  // P(W < K) = α: p_k Φ((K − m_k)/σ_k) >= kTailShare α) is taken: conservative for whichever
  // class the road is in.
  double limit = std::clamp(quantile / (to_m - from_m), 0.0, o.abs_demand_mps2);
  if (ramp_m > 0.0) {
    double best = -1.0;
    for (std::size_t k = 0; k < whole.size(); ++k) {
      const gp::WorkStats& w = whole[k];
      if (!(class_weights_[k] > 0.0) || !(w.std_J_per_kg > 0.0)) continue;
      const double tail = class_weights_[k] * gp::NormalCdf((quantile - w.mean_J_per_kg) / w.std_J_per_kg);
      if (tail < kTailShare * o.risk) continue;
      const gp::WorkStats ramp = class_posteriors_[k].Work(from_m, from_m + ramp_m);
      const gp::WorkStats rest = class_posteriors_[k].Work(from_m + ramp_m, to_m);
      const double var = w.std_J_per_kg * w.std_J_per_kg;
      const double cov =
          0.5 * (var + ramp.std_J_per_kg * ramp.std_J_per_kg - rest.std_J_per_kg * rest.std_J_per_kg);
      const double d_k = std::clamp((ramp.mean_J_per_kg + (quantile - w.mean_J_per_kg) * cov / var) / ramp_m,
                                    0.0, o.abs_demand_mps2);
      best = std::max(best, d_k);
    }
    if (best >= 0.0) limit = best;
  }
  return FullStopSpeedFor(quantile, limit);
}

double Supervisor::PointwiseLowerIntegral(double ego_m, double from_m, double to_m, double hold) const {
  // g ∫ max(0, m_lower) by composite Simpson on panels of at most 0.25 m (m_lower is smooth
  // on the scale of ℓ and of the sigmoid widths; the clamp at 0 only bites where no
  // braking can be guaranteed).
  if (!(to_m > from_m)) return 0.0;
  const int panels = 2 * std::max(1, static_cast<int>(std::ceil((to_m - from_m) / 0.5)));
  const double h = (to_m - from_m) / panels;
  double sum = 0.0;
  for (int k = 0; k <= panels; ++k) {
    const double w = (k == 0 || k == panels) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    const double x = from_m + k * h;
    sum += w * std::max(0.0, mixture_ ? MixtureLower(x) : field_->Lower(x, ego_m, options_.risk, hold));
  }
  return problem_.gravity_mps2 * sum * h / 3.0;
}

void Supervisor::FullBrakingCommand(double speed_mps, double position_m) {
  if (UsesAbs()) {
    output_.command_mps2 = speed_mps > options_.target_speed_mps ? -options_.abs_demand_mps2 : 0.0;
    return;
  }
  // m_lower at the ego; should the GP give a non-finite value there, the perception lower
  // envelope μ_envL (finite by construction) stands in, so the fallback never commands NaN.
  double mu = problem_.mu_lower[0];
  if (!std::isfinite(mu)) mu = std::max(0.0, field_->options().envelope.Lower(position_m));
  output_.command_mps2 = speed_mps > options_.target_speed_mps ? -problem_.gravity_mps2 * mu : 0.0;
}

bool Supervisor::CertainlyInfeasible() const {
  const MpcProblem& p = problem_;
  if (p.terminal == TerminalKind::kNone) return false;
  if (p.terminal == TerminalKind::kTailBound && p.terminal_speed_sq_bound < p.min_speed_mps * p.min_speed_mps)
    return false;  // handed to the solver, which must report it (see supervisor.h)
  double v = p.initial_speed_mps, a = p.initial_accel_mps2;
  double v_stop = v;
  for (int i = 0; i < p.intervals; ++i) {
    double vn = 0.0, an = 0.0;
    Rk4Step(p, v, a, -p.gravity_mps2 * p.mu_lower[i], &vn, &an);
    // (40d) at node i+1 < N admits |a_v| <= max(a_cmax, g m_lower): no feasible plan
    // decelerates harder there, so the rollout's state is projected onto that bound.
    if (i + 1 < p.intervals)
      an = std::max(an, -std::max(p.comfort_accel_mps2, p.gravity_mps2 * p.mu_lower[i + 1]));
    if (!(vn <= v) || !(vn >= p.min_speed_mps)) return false;
    v = vn;
    a = an;
    if (i + 1 == p.stop_node) v_stop = v;
  }
  if (p.terminal == TerminalKind::kTailBound) return v * v > p.terminal_speed_sq_bound + 1e-3;
  return v_stop > p.stop_speed_mps + 1e-3;
}

const ControlOutput& Supervisor::Update(const EgoState& ego, const StoppingRequirement& req) {
  const SupervisorOptions& o = options_;
  const int n = problem_.intervals;
  const double ds = problem_.step_m;
  const double s = ego.position_m;
  output_.fallback = false;
  output_.solved = false;
  output_.skipped_infeasible = false;
  output_.status = SolveStatus::kSuccess;
  output_.tail = TailStats{};
  output_.stop_node = 0;

  // 1. Available distance (27)-(30).
  const double hold = OcclusionHold(o, req);
  PrepareClasses(s, hold);
  const ClassMixtureView view{class_posteriors_, class_weights_};
  const AvailableDistance avail = ComputeAvailableDistance(o, *field_, ego, req, mixture_ ? &view : nullptr);
  output_.available_distance_m = avail.effective_m;
  output_.required_distance_m = avail.required_m;
  output_.lead_stopping_m = avail.lead_stopping_m;

  // 2. Per-node data.
  const bool whole_stop = o.braking_model == BrakingModel::kWholeStop;
  // kFullStop plans for its stop during the cruise (constant-distance requirement) only.
  const bool full_stop =
      o.braking_model == BrakingModel::kFullStop && req.kind == StoppingRequirement::Kind::kConstantDistance;
  double quantile_prev = 0.0;  // W_q(s, s + ρ_i), kWholeStop
  // One posterior for the N + 1 nodes, as FrictionField::Lower sets it up per call: the
  // same values without N + 1 set-ups.
  std::optional<gp::PosteriorRef> posterior;
  if (!whole_stop && !mixture_) posterior.emplace(*field_, s, hold);
  for (int i = 0; i <= n; ++i) {
    problem_.ref_speed_mps[i] = o.ref_speed_mps;
    problem_.max_speed_mps[i] = o.ref_speed_mps + o.max_speed_offset_mps;
    double lower;
    if (whole_stop) {
      // g m_eff,i δs = W_q(s, s + ρ_{i+1}) − W_q(s, s + ρ_i) (see BrakingModel).
      const double quantile_next = WorkQuantile(s, s, s + (i + 1) * ds, hold);
      lower = (quantile_next - quantile_prev) / (problem_.gravity_mps2 * ds);
      quantile_prev = quantile_next;
    } else if (mixture_) {
      lower = MixtureLower(s + i * ds);  // the mixture's pointwise α-quantile (37)
    } else {
      lower = (*posterior)->Lower(s + i * ds, o.risk);
    }
    // NaN stays NaN (the solver reports kNonFinite); std::max would turn it into 0.
    problem_.mu_lower[i] = std::isfinite(lower) ? std::max(0.0, lower) : lower;
  }
  const double accel_limit =
      std::isfinite(problem_.mu_lower[0])
          ? std::max(o.comfort_accel_mps2, problem_.gravity_mps2 * problem_.mu_lower[0])
          : o.comfort_accel_mps2;
  problem_.initial_speed_mps = ego.speed_mps;
  problem_.initial_accel_mps2 = std::clamp(ego.accel_mps2, -accel_limit, accel_limit);

  // 3. Mode.
  if (UsesAbs()) {
    if (ego.speed_mps <= o.target_speed_mps || req.kind == StoppingRequirement::Kind::kConstantDistance) {
      abs_latched_ = false;
    } else if (ego.abs_active && output_.command_mps2 < 0.0) {
      // ABS while braking (not traction control while driving): output_ still holds the
      // previous update's command here.
      abs_latched_ = true;
    }
    if (o.braking_model == BrakingModel::kAbsTight && !abs_latched_ &&
        req.kind == StoppingRequirement::Kind::kObstacle && ego.speed_mps > o.target_speed_mps &&
        StopConstraintTight(ego, avail.effective_m, hold)) {
      abs_latched_ = true;
      ++tight_latches_;
    }
    if ((o.braking_model == BrakingModel::kAbsFull || o.braking_model == BrakingModel::kFullStop) &&
        req.kind == StoppingRequirement::Kind::kObstacle && ego.speed_mps > o.target_speed_mps) {
      abs_latched_ = true;
    }
  }
  if (abs_latched_ || avail.effective_m < o.full_braking_below_m || ego.speed_mps < o.min_speed_mps) {
    output_.mode = ControlMode::kFullBraking;
    FullBrakingCommand(ego.speed_mps, s);
    return output_;
  }
  if (avail.effective_m <= o.horizon_m) {
    output_.mode = ControlMode::kInHorizonStop;
    problem_.terminal = TerminalKind::kInHorizonStop;
    problem_.stop_node = std::clamp(static_cast<int>(std::lround(avail.effective_m / ds)), 1, n);
    problem_.stop_speed_mps = o.target_speed_mps;
    output_.stop_node = problem_.stop_node;
  } else {
    output_.mode = ControlMode::kTail;
    const bool shared_road =
        o.lead_friction == LeadFriction::kSharedRoad && req.kind == StoppingRequirement::Kind::kLead;
    if (shared_road) {
      // (S2) over the gap replaces (32), whatever the braking model's tail form
      // (controller/shared_road.h).
      output_.tail = ComputeSharedRoadTail(o, *field_, s, req.lead_position_m, req.lead_speed_mps,
                                           req.lead_position_m + avail.lead_stopping_m, avail.buffer_m, hold);
      if (mixture_) {
        // (S2) with the mixture's quantile of the gap functional F; the logged F is the
        // stated class's.
        mixture_scratch_.clear();
        for (std::size_t k = 0; k < class_fields_.size(); ++k) {
          const gp::FrictionField& f = k == 0 ? *field_ : *class_fields_[k];
          const gp::WorkStats w =
              class_weights_[k] > 0.0
                  ? SharedRoadGapWork(f, s, output_.tail.from_m, output_.tail.to_m,
                                      req.lead_position_m + avail.lead_stopping_m, o.standstill_gap_m, hold)
                        .total
                  : gp::WorkStats{};
          mixture_scratch_.push_back({class_weights_[k], w.mean_J_per_kg, w.std_J_per_kg});
        }
        output_.tail.terminal_speed_sq_bound =
            req.lead_speed_mps * req.lead_speed_mps +
            2.0 * gp::MixtureQuantile(mixture_scratch_, o.risk, kWorkTolerance_J_per_kg);
      }
    } else if (full_stop) {
      output_.tail = TailStats{};  // filled below from the nodes' stops
      output_.tail.active = true;
    } else {
      output_.tail =
          ComputeTail(*field_, s, o.horizon_m, avail.effective_m, o.target_speed_mps, o.risk, hold);
      if (mixture_ && output_.tail.active) {
        // (32) with the mixture's work quantile; the logged work stays the stated class's.
        output_.tail.terminal_speed_sq_bound =
            o.target_speed_mps * o.target_speed_mps +
            2.0 * MixtureWorkQuantile(output_.tail.from_m, output_.tail.to_m, nullptr);
      }
    }
    const double vf2 = o.target_speed_mps * o.target_speed_mps;
    if (!shared_road && (o.braking_model == BrakingModel::kPointwiseTail ||
                         o.braking_model == BrakingModel::kPointwiseTailAbs)) {
      output_.tail.terminal_speed_sq_bound =
          vf2 + 2.0 * PointwiseLowerIntegral(s, output_.tail.from_m, output_.tail.to_m, hold);
    } else if (!shared_road && whole_stop) {
      output_.tail.terminal_speed_sq_bound = vf2 + 2.0 * (WorkQuantile(s, s, output_.tail.to_m, hold) -
                                                          WorkQuantile(s, s, output_.tail.from_m, hold));
    } else if (full_stop) {
      // V_i <= V_max,i at the nodes (40c) and V_N² <= V_max,N² for the tail: the stop from
      // each node, over S*_eff from it (the requirement moves with the car).
      // The tail shown in the logs is node N's stop.
      for (int i = 1; i <= n; ++i) {
        const double from = s + i * ds;
        const double cap = problem_.max_speed_mps[i];
        gp::WorkStats* work = i == n ? &output_.tail.work : nullptr;
        problem_.max_speed_mps[i] =
            std::min(cap, FullStopSpeedLimit(s, from, from + avail.effective_m, cap, hold, work));
      }
      output_.tail.from_m = s + n * ds;
      output_.tail.to_m = output_.tail.from_m + avail.effective_m;
      output_.tail.terminal_speed_sq_bound = problem_.max_speed_mps[n] * problem_.max_speed_mps[n];
    }
    output_.tail.terminal_speed_bound_mps = output_.tail.terminal_speed_sq_bound >= 0.0
                                                ? std::sqrt(output_.tail.terminal_speed_sq_bound)
                                                : std::numeric_limits<double>::quiet_NaN();
    problem_.terminal = TerminalKind::kTailBound;
    problem_.terminal_speed_sq_bound = output_.tail.terminal_speed_sq_bound;
  }

  // 4. Warm start from the previous plan shifted by the distance travelled.
  const MpcSolution* warm = nullptr;
  if (have_warm_) {
    const double travelled = s - warm_position_m_;
    if (travelled >= 0.0 && travelled < o.horizon_m && std::isfinite(travelled)) {
      ShiftWarmStart(problem_, last_good_, travelled, &warm_);
      warm = &warm_;
    }
  }

  // 5. Solve; fall back on any failure.
  if (o.skip_certainly_infeasible && CertainlyInfeasible()) {
    output_.skipped_infeasible = true;
    output_.fallback = true;
    output_.status = SolveStatus::kInfeasible;
    ++infeasible_skips_;
    FullBrakingCommand(ego.speed_mps, s);
    return output_;
  }
  solver_->Solve(problem_, warm, &solution_);
  output_.solved = true;
  output_.status = solution_.status;
  const bool ok = solution_.ok() && Finite(solution_.command_mps2) && Finite(solution_.speed_mps) &&
                  !solution_.command_mps2.empty();
  if (!ok) {
    if (solution_.status == SolveStatus::kSuccess) output_.status = SolveStatus::kNonFinite;
    output_.fallback = true;
    ++solver_failures_;
    FullBrakingCommand(ego.speed_mps, s);
    return output_;
  }
  output_.command_mps2 = solution_.command_mps2[0];
  last_good_.speed_mps.assign(solution_.speed_mps.begin(), solution_.speed_mps.end());
  last_good_.accel_mps2.assign(solution_.accel_mps2.begin(), solution_.accel_mps2.end());
  last_good_.command_mps2.assign(solution_.command_mps2.begin(), solution_.command_mps2.end());
  last_good_.slack.assign(solution_.slack.begin(), solution_.slack.end());
  // The multipliers too (the fast backend warm-starts its duals from them).
  last_good_.multipliers.assign(solution_.multipliers.begin(), solution_.multipliers.end());
  last_good_.multipliers_per_node = solution_.multipliers_per_node;
  last_good_.multipliers_backend = solution_.multipliers_backend;
  have_warm_ = true;
  warm_position_m_ = s;
  return output_;
}

}  // namespace fasp::controller
