// Closed-loop simulation of one run: controller at the control rate, plant at 1 ms,
// lead vehicle, events and metrics (see closed_loop.h for the hit definitions).
#include "sim/run/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "controller/mpc_solver.h"
#include "controller/rss_baseline.h"
#include "controller/shared_road.h"
#include "controller/stopping_distance.h"
#include "controller/tail_constraint.h"
#include "gp/friction_mixture.h"
#include "gp/friction_sampler.h"
#include "gp/normal_rng.h"
#include "results/statistics.h"
#include "sim/plant/friction_estimator.h"
#include "sim/plant/lead_vehicle.h"
#include "sim/plant/vehicle_plant.h"
#include "sim/run/seeding.h"
#include "sim/run/truth_innovations.h"

namespace fasp::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Lerp(double a, double b, double t) {
  return a + (b - a) * t;
}

results::ControlMode ToResults(controller::ControlMode mode) {
  switch (mode) {
    case controller::ControlMode::kTail:
      return results::ControlMode::kTail;
    case controller::ControlMode::kInHorizonStop:
      return results::ControlMode::kInHorizonStop;
    case controller::ControlMode::kFullBraking:
      return results::ControlMode::kFullBraking;
  }
  return results::ControlMode::kTail;
}

results::SolverStatus ToResults(controller::SolveStatus status) {
  switch (status) {
    case controller::SolveStatus::kSuccess:
      return results::SolverStatus::kSolved;
    case controller::SolveStatus::kInfeasible:
      return results::SolverStatus::kInfeasible;
    case controller::SolveStatus::kIterationLimit:
      return results::SolverStatus::kIterationLimit;
    case controller::SolveStatus::kNonFinite:
      return results::SolverStatus::kNonFinite;
    case controller::SolveStatus::kFailure:
      return results::SolverStatus::kFailure;
  }
  return results::SolverStatus::kFailure;
}

void JerkMetrics(const std::vector<double>& accel, double dt, RunMetrics* m) {
  if (accel.size() < 3) {
    m->rms_jerk_mps3 = kNaN;
    m->p95_abs_jerk_mps3 = kNaN;
    return;
  }
  std::vector<double> jerk;
  jerk.reserve(accel.size());
  double sq = 0.0;
  for (size_t i = 1; i < accel.size(); ++i) {
    double j = (accel[i] - accel[i - 1]) / dt;
    sq += j * j;
    jerk.push_back(std::abs(j));
  }
  m->rms_jerk_mps3 = std::sqrt(sq / jerk.size());
  m->p95_abs_jerk_mps3 = results::Quantile(std::move(jerk), 0.95);
}

// g ∫_from^to μ for the piecewise-linear truth (exact: trapezoids between the grid nodes).
double TrueWork(const gp::FrictionProfile& truth, double from_m, double to_m) {
  if (!(to_m > from_m)) return 0.0;
  double sum = 0.0, a = from_m;
  double fa = truth.At(a);
  const double k0 = std::floor((from_m - truth.start_m) / truth.step_m) + 1.0;
  for (double k = k0;; k += 1.0) {
    const double b = std::min(to_m, truth.start_m + k * truth.step_m);
    const double fb = truth.At(b);
    sum += 0.5 * (fa + fb) * (b - a);
    a = b;
    fa = fb;
    if (b >= to_m) break;
  }
  return gp::kGravity_mps2 * sum;
}

// W_q (25) over [from, to] as the planner sees it from ego_m.
double PlannedWorkQuantile(const gp::FrictionField& field, double from_m, double to_m, double ego_m,
                           double hold_m, double risk) {
  return controller::WorkQuantile(field.Work(from_m, to_m, ego_m, hold_m), risk);
}

// Plant steps per control update.
long ControlEvery(const Scenario& sc) {
  return std::max(1L, std::lround(1.0 / (sc.sim.control_rate_hz * sc.sim.plant_step_s)));
}

// What a run fixes before its first step.
struct RunContext {
  explicit RunContext(const Scenario& scenario)
      : sc(scenario),
        co(scenario.controller),
        aeb(scenario.mode == Mode::kAeb),
        mpc(scenario.controller_kind == ControllerKind::kMpc),
        dt(scenario.sim.plant_step_s),
        control_every(ControlEvery(scenario)),
        log_every(std::max(1L, std::lround(scenario.sim.log_step_s / dt))),
        max_steps(std::lround(scenario.sim.max_time_s / dt)),
        vf(co.target_speed_mps),
        gap_min(co.standstill_gap_m) {}
  const Scenario& sc;
  const controller::SupervisorOptions& co;
  const bool aeb;
  const bool mpc;
  const double dt;
  const long control_every;
  const long log_every;
  const long max_steps;
  const double vf;
  const double gap_min;
};

// The stopping requirement behind the lead vehicle (28)-(29).
controller::StoppingRequirement LeadRequirement(const LeadVehicle& lead) {
  controller::StoppingRequirement req;
  req.kind = controller::StoppingRequirement::Kind::kLead;
  req.lead_position_m = lead.position_m();
  req.lead_speed_mps = lead.speed_mps();
  return req;
}

// The log of a run before its first step: its identity and the metrics not yet known (NaN).
RunLog StartLog(const RunContext& c, const gp::FrictionProfile& truth, std::uint64_t run_seed,
                int run_index) {
  RunLog log;
  log.stop_time_s = kNaN;
  log.scenario_name = c.sc.name;
  log.seed = run_seed;
  log.run_index = run_index;
  RunMetrics& m = log.metrics;
  m.pre_braking_speed_mps = kNaN;
  m.impact_speed_mps = kNaN;
  m.pre_braking_gap_m = kNaN;
  m.friction_bound = kNaN;
  m.true_mu_min = truth.min();
  m.true_mu_mean = truth.mean();
  m.braking_work_true_J_per_kg = kNaN;
  m.braking_work_quantile_J_per_kg = kNaN;
  m.margin_J_per_kg = kNaN;
  m.cruise_time_gap_s = kNaN;
  return log;
}

// The lead vehicle follows the particle model (3) with the ego's τ_av, k_d (§X); in AEB it
// stays unused at the origin.
LeadVehicle MakeLead(const RunContext& c) {
  LeadVehicleParams lead_params;
  lead_params.tau_av_s = c.co.lag_s;
  lead_params.drag_per_m = c.co.drag_per_m;
  lead_params.brake_at_m = c.sc.acc.lead_brake_at_m;
  lead_params.final_speed_mps = c.vf;
  LeadVehicle lead(lead_params);
  if (!c.aeb) lead.Reset(c.sc.initial_position_m + c.sc.acc.initial_gap_m, c.sc.acc.lead_speed_mps);
  return lead;
}

// The ego's own friction estimation: its sensors, its estimator and the observations it has
// produced so far (each logged as it arrives). Idle unless started.
struct OwnEstimation {
  std::optional<SensorModel> sensors;
  std::optional<FrictionEstimator> estimator;
  std::vector<EstimatedObservation> observations;

  void Start(const Scenario& sc, std::uint64_t run_seed, const VehiclePlant& plant,
             const gp::FrictionField& prior) {
    sensors.emplace(sc.estimation, MixSeed(run_seed, 0x53454E534F52ull));  // "SENSOR"
    estimator.emplace(sc.estimation, plant.params(), prior);
  }
  // After a plant step of dt.
  void Step(const VehiclePlant& plant, double dt, RunLog* log) {
    if (!estimator) return;
    const std::size_t before = observations.size();
    estimator->Feed(sensors->Read(plant), dt, &observations);
    for (std::size_t i = before; i < observations.size(); ++i) {
      const EstimatedObservation& o = observations[i];
      log->observations.push_back({o.time_s, o.observation.at_m, o.observation.mu, o.observation.noise_std,
                                   o.source == ObservationSource::kAbs ? "abs" : "slip_slope"});
    }
  }
};

// Closed-loop estimation. The planner's field: the prior when off; else the
// prior conditioned at every control update on the file's observations, the fleet reports
// (noise grown with their age) and the estimator's observations so far. The truth stays
// the run's one sampled road; the sensors and the simulated reports have their own random
// streams, so turning estimation on does not change the road.
//
// Sequential conditioning (gp::ObservationFilter): an observation (own, report or the
// file's) at least estimation.freeze_margin_m behind the ego is folded into the Kalman
// filter along s once, in position order (O(1) each; one arriving behind the filter's last
// position rebuilds the filter from the folded list, O(n), which the margin makes rare);
// the others condition each update explicitly. Reports are folded with their noise at that
// moment (their later growth concerns road the car has driven). The result equals
// conditioning on everything at once (tests/gp/sequential_posterior_test).
class PlanningFieldUpdater {
 public:
  // `planning` null: estimation off (the planner's field is `prior`). The simulated fleet
  // reports are drawn here, from the truth, and logged.
  PlanningFieldUpdater(const Scenario& sc, const gp::FrictionField& prior, gp::FrictionField* planning,
                       const gp::FrictionProfile& truth, std::uint64_t run_seed, RunLog* log)
      : sc_(sc), prior_(prior), planning_(planning) {
    std::vector<gp::FrictionObservation> reports_mu;  // reports as observations (noise at t = 0)
    if (on()) {
      gp::NormalRng report_rng(MixSeed(run_seed, 0x5245504F5254ull));  // "REPORT"
      for (const FrictionReport& r : sc.reports) {
        gp::FrictionObservation o;
        o.at_m = r.at_m;
        o.noise_std = ReportNoiseStd(r, sc.estimation.report_drift_per_sqrt_s, 0.0);
        o.mu = std::isnan(r.mu) ? truth.At(r.at_m) + o.noise_std * report_rng() : r.mu;
        reports_mu.push_back(o);
        log->observations.push_back({0.0, o.at_m, o.mu, o.noise_std, "report"});
      }
    }
    for (const gp::FrictionObservation& o : prior.options().observations) pending_.push_back({o, -1});
    for (std::size_t i = 0; i < reports_mu.size(); ++i)
      pending_.push_back({reports_mu[i], static_cast<int>(i)});
    if (on()) filter_.emplace(prior);
  }

  bool on() const { return planning_ != nullptr; }
  const gp::FrictionField& field() const { return on() ? *planning_ : prior_; }
  // log p(observations folded so far | this prior) (gp::ObservationFilter::log_likelihood).
  double log_likelihood() const { return filter_ ? filter_->log_likelihood() : 0.0; }

  // The planner's field at time t with the ego at ego_m, given the estimator's observations
  // so far.
  void Update(double t, double ego_m, const std::vector<EstimatedObservation>& own) {
    if (!on()) return;
    for (; own_used_ < own.size(); ++own_used_) {
      pending_.push_back({own[own_used_].observation, -1});
      dirty_ = true;
    }
    const double freeze_at = ego_m - sc_.estimation.freeze_margin_m;
    std::vector<gp::FrictionObservation> ready;
    std::size_t keep = 0;
    for (std::size_t i = 0; i < pending_.size(); ++i) {
      if (pending_[i].observation.at_m <= freeze_at) {
        gp::FrictionObservation o = pending_[i].observation;
        o.noise_std = NoiseAt(pending_[i], t);
        ready.push_back(o);
      } else {
        pending_[keep++] = pending_[i];
      }
    }
    pending_.resize(keep);
    if (!ready.empty()) Fold(std::move(ready));
    if (!dirty_ && sc_.reports.empty()) return;
    conditioning_ = Unfolded(t);
    dirty_ = false;
    planning_->ReplaceObservations(conditioning_, filter_->state());
  }

  // The whole posterior (behind the ego too), for the logged bands only.
  gp::FrictionField FullPosterior(double t) const {
    gp::FrictionField f(prior_);
    std::vector<gp::FrictionObservation> all = folded_;
    const std::vector<gp::FrictionObservation> rest = Unfolded(t);
    all.insert(all.end(), rest.begin(), rest.end());
    f.ReplaceObservations(std::move(all));
    return f;
  }

 private:
  struct Pending {
    gp::FrictionObservation observation;
    int report = -1;  // index into sc.reports (noise grows with t), or -1
  };

  double NoiseAt(const Pending& p, double t) const {
    return p.report < 0 ? p.observation.noise_std
                        : ReportNoiseStd(sc_.reports[static_cast<std::size_t>(p.report)],
                                         sc_.estimation.report_drift_per_sqrt_s, t);
  }

  // The observations not folded yet, with their noise at time t.
  std::vector<gp::FrictionObservation> Unfolded(double t) const {
    std::vector<gp::FrictionObservation> out;
    for (const Pending& p : pending_) {
      gp::FrictionObservation o = p.observation;
      o.noise_std = NoiseAt(p, t);
      out.push_back(o);
    }
    return out;
  }

  // Folds observations that have fallen behind the freeze margin into the filter.
  void Fold(std::vector<gp::FrictionObservation> ready) {
    dirty_ = true;
    auto by_position = [](const gp::FrictionObservation& a, const gp::FrictionObservation& b) {
      return a.at_m < b.at_m;
    };
    std::stable_sort(ready.begin(), ready.end(), by_position);
    const bool in_order = filter_->count() == 0 || ready.front().at_m >= filter_->last_m();
    folded_.insert(folded_.end(), ready.begin(), ready.end());
    if (in_order) {
      for (const gp::FrictionObservation& o : ready) filter_->Add(o);
    } else {
      std::stable_sort(folded_.begin(), folded_.end(), by_position);
      filter_.emplace(prior_);
      for (const gp::FrictionObservation& o : folded_) filter_->Add(o);
    }
  }

  const Scenario& sc_;
  const gp::FrictionField& prior_;
  gp::FrictionField* planning_;
  std::vector<Pending> pending_;
  std::vector<gp::FrictionObservation> folded_, conditioning_;
  std::optional<gp::ObservationFilter> filter_;
  std::size_t own_used_ = 0;
  bool dirty_ = true;
};

// One control update: the command (held until the next update), the fallback counts and
// solve times in the metrics, and with keep_log the update's record (mode, solve, plan,
// posterior bands).
class ControlStep {
 public:
  ControlStep(const RunContext& c, controller::Supervisor* supervisor, const PlanningFieldUpdater& planning,
              const RunOptions& options)
      : c_(c), supervisor_(supervisor), planning_(planning), options_(options) {}

  void Update(double t, const VehiclePlant& plant, const LeadVehicle& lead, RunMetrics* m, RunLog* log) {
    const double s = plant.position_m();
    const double v = plant.speed_mps();
    ControlRecord rec;
    rec.time_s = t;
    rec.position_m = s;
    rec.speed_mps = v;
    if (c_.mpc) {
      Mpc(plant, lead, m, &rec);
    } else {
      Rss(s, v, lead, &rec);
    }
    rec.command_mps2 = command_;
    if (planning_.on() && options_.keep_log) RecordPosterior(t, s, lead, &rec);
    if (options_.keep_log) log->controls.push_back(std::move(rec));
  }
  double command() const { return command_; }
  // m_lower at the ego at the last update (the run's friction bound when braking starts).
  double mu_lower0() const { return mu_lower0_; }

 private:
  controller::StoppingRequirement Requirement(double s, const LeadVehicle& lead) const {
    if (!c_.aeb) return LeadRequirement(lead);
    controller::StoppingRequirement req;
    if (s < c_.sc.aeb.braking_start_m) {
      req.kind = controller::StoppingRequirement::Kind::kConstantDistance;
      req.distance_m = c_.sc.aeb.cruise_stopping_distance_m;
    } else {
      req.kind = controller::StoppingRequirement::Kind::kObstacle;
      req.obstacle_m = c_.sc.aeb.stop_at_m;
    }
    return req;
  }

  void Mpc(const VehiclePlant& plant, const LeadVehicle& lead, RunMetrics* m, ControlRecord* rec) {
    const double s = plant.position_m();
    controller::EgoState ego{s, plant.speed_mps(), plant.tangential_accel_mps2(),
                             plant.abs_active()};  // a_v = dV/dt + k_d V² (3)
    const controller::ControlOutput& out = supervisor_->Update(ego, Requirement(s, lead));
    command_ = out.command_mps2;
    mu_lower0_ = supervisor_->problem().mu_lower.empty() ? kNaN : supervisor_->problem().mu_lower[0];
    if (out.fallback) CountFallback(out, m);
    if (out.solved && options_.solve_times_s)
      options_.solve_times_s->push_back(supervisor_->plan().solve_time_s);
    if (out.solved) m->solve_time_s_total += supervisor_->plan().solve_time_s;
    if (options_.keep_log) RecordSolve(out, s, rec);
  }

  static void CountFallback(const controller::ControlOutput& out, RunMetrics* m) {
    ++m->fallback_steps;
    FallbackReasons& why = m->fallback_reasons;
    if (out.skipped_infeasible) {
      ++why.proven_infeasible;
    } else if (out.status == controller::SolveStatus::kInfeasible) {
      ++why.solver_infeasible;
    } else if (out.status == controller::SolveStatus::kIterationLimit) {
      ++why.iteration_limit;
    } else if (out.status == controller::SolveStatus::kNonFinite) {
      ++why.non_finite;
    } else {
      ++why.other;
    }
  }

  void RecordSolve(const controller::ControlOutput& out, double s, ControlRecord* rec) const {
    rec->mode = ToResults(out.mode);
    rec->status =
        (out.solved || out.skipped_infeasible) ? ToResults(out.status) : results::SolverStatus::kNone;
    rec->fallback = out.fallback;
    rec->iterations = out.solved ? supervisor_->plan().iterations : 0;
    rec->solve_time_s = out.solved ? supervisor_->plan().solve_time_s : 0.0;
    rec->available_distance_m = out.available_distance_m;
    rec->has_tail = out.tail.active;
    rec->tail_from_m = out.tail.from_m;
    rec->tail_to_m = out.tail.to_m;
    rec->tail_work_mean_J_per_kg = out.tail.work.mean_J_per_kg;
    rec->tail_work_std_J_per_kg = out.tail.work.std_J_per_kg;
    rec->terminal_speed_bound_mps = out.tail.terminal_speed_bound_mps;
    if (options_.keep_plans && out.solved && !out.fallback) RecordPlan(s, rec);
  }

  void RecordPlan(double s, ControlRecord* rec) const {
    const controller::MpcProblem& p = supervisor_->problem();
    const controller::MpcSolution& sol = supervisor_->plan();
    rec->plan.resize(p.intervals + 1);
    for (int i = 0; i <= p.intervals; ++i) {
      PlanNode& n = rec->plan[i];
      n.s_m = s + i * p.step_m;
      n.speed_mps = sol.speed_mps[i];
      n.accel_mps2 = sol.accel_mps2[i];
      n.command_mps2 = i < p.intervals ? sol.command_mps2[i] : kNaN;
      n.slack = i < p.intervals ? sol.slack[i] : kNaN;
      n.mu_lower = p.mu_lower[i];
    }
  }

  void Rss(double s, double v, const LeadVehicle& lead, ControlRecord* rec) {
    controller::RssInputs in;
    in.ego_position_m = s;
    in.ego_speed_mps = v;
    in.lead_position_m = lead.position_m();
    in.lead_speed_mps = lead.speed_mps();
    controller::RssOutput out = controller::RssBaselineCommand(c_.co, c_.sc.rss.k1, c_.sc.rss.k2,
                                                               planning_.field(), in, c_.sc.rss.reading);
    command_ = out.command_mps2;
    mu_lower0_ = out.mean_lower_bound;
    if (options_.keep_log) {
      rec->mode = results::ControlMode::kRss;
      rec->status = results::SolverStatus::kNone;
      rec->available_distance_m = out.min_distance_m;
    }
  }

  // The posterior's bounds on [s − 20 m, s + 100 m] (the frames' road).
  void RecordPosterior(double t, double s, const LeadVehicle& lead, ControlRecord* rec) const {
    const double hold =
        c_.mpc && !c_.aeb ? controller::OcclusionHold(c_.co, LeadRequirement(lead)) : gp::kNoHold;
    const gp::FrictionField everything = planning_.FullPosterior(t);
    const gp::PlanningPosterior post = everything.Posterior(s, hold);
    for (int i = 0; i <= 60; ++i) {
      const double x = s - 20.0 + 2.0 * i;
      rec->posterior_s_m.push_back(x);
      rec->posterior_lower.push_back(post.Lower(x, c_.co.risk));
      rec->posterior_upper.push_back(post.Upper(x, c_.co.risk));
    }
  }

  const RunContext& c_;
  controller::Supervisor* supervisor_;
  const PlanningFieldUpdater& planning_;
  const RunOptions& options_;
  double command_ = 0.0;
  double mu_lower0_ = kNaN;
};

// The decimated plant sample at time t (position s, speed v).
PlantSample SampleOf(double t, double s, double v, const VehiclePlant& plant, const LeadVehicle& lead,
                     const gp::FrictionProfile& truth, double command, bool aeb) {
  PlantSample ps;
  ps.time_s = t;
  ps.position_m = s;
  ps.speed_mps = v;
  ps.accel_mps2 = plant.accel_mps2();
  ps.command_mps2 = command;
  ps.pitch_rad = plant.pitch_rad();
  ps.front_load_N = plant.front_load_N();
  ps.rear_load_N = plant.rear_load_N();
  ps.front_slip = plant.front_slip();
  ps.rear_slip = plant.rear_slip();
  ps.true_mu_front = truth.At(plant.front_axle_position_m());
  ps.true_mu_rear = truth.At(plant.rear_axle_position_m());
  ps.abs_active = plant.abs_active();
  ps.lead_position_m = aeb ? kNaN : lead.position_m();
  ps.lead_speed_mps = aeb ? kNaN : lead.speed_mps();
  ps.gap_m = aeb ? kNaN : lead.position_m() - s;
  return ps;
}

// AEB events: the braking point (pre-braking speed, friction bound, attribution as the
// planner sees the braking stretch), V_f reached before the stop point (safe), the stop
// point reached (a hit).
class AebEvents {
 public:
  explicit AebEvents(const RunContext& c) : c_(c) {}

  // Attribution before the run: the true braking work over [braking start, stop point]
  // against its quantile under the prior.
  void Begin(const gp::FrictionProfile& truth, const gp::FrictionField& prior, RunMetrics* m) const {
    m->braking_work_true_J_per_kg = TrueWork(truth, c_.sc.aeb.braking_start_m, c_.sc.aeb.stop_at_m);
    Attribute(prior, m);
  }

  // After the plant step from (s, v) at time t to (s1, v1); true when the run ends.
  bool Step(double t, double s, double v, double s1, double v1, double mu_lower0,
            PlanningFieldUpdater* planning, const std::vector<EstimatedObservation>& own, RunMetrics* m,
            RunLog* log) {
    const AebOptions& a = c_.sc.aeb;
    if (s < a.braking_start_m && s1 >= a.braking_start_m) {
      m->pre_braking_speed_mps = Lerp(v, v1, (a.braking_start_m - s) / std::max(s1 - s, 1e-12));
      m->friction_bound = mu_lower0;
      if (planning->on()) {
        // Attribution as the planner sees the braking stretch now, with what it has learnt.
        planning->Update(t, s, own);
        Attribute(planning->field(), m);
      }
    }
    if (!reached_vf_ && v1 <= c_.vf && s1 <= a.stop_at_m) {
      reached_vf_ = true;
      log->stop_time_s = t + c_.dt;
      return true;  // V_f reached before the stop point: safe
    }
    if (s1 >= a.stop_at_m) {
      log->stop_time_s = t + c_.dt;
      m->hit = true;
      m->impact_speed_mps = Lerp(v, v1, (a.stop_at_m - s) / std::max(s1 - s, 1e-12));
      m->margin_J_per_kg = -0.5 * (m->impact_speed_mps * m->impact_speed_mps - c_.vf * c_.vf);
      return true;
    }
    return false;
  }

 private:
  void Attribute(const gp::FrictionField& field, RunMetrics* m) const {
    const AebOptions& a = c_.sc.aeb;
    m->braking_work_quantile_J_per_kg = PlannedWorkQuantile(field, a.braking_start_m, a.stop_at_m,
                                                            a.braking_start_m, gp::kNoHold, c_.co.risk);
    m->friction_event = m->braking_work_true_J_per_kg < m->braking_work_quantile_J_per_kg;
  }

  const RunContext& c_;
  bool reached_vf_ = false;
};

// ACC events: the lead starts braking (pre-braking gap, friction bound, attribution), the
// gap falls below Δd_min (a hit), the lead has stopped braking and the ego is no faster for
// 1 s (done).
class AccEvents {
 public:
  explicit AccEvents(const RunContext& c) : c_(c) {}

  // After the plant step at time t to (s1, v1); true when the run ends.
  bool Step(double t, double s1, double v1, const LeadVehicle& lead, const gp::FrictionProfile& truth,
            const gp::FrictionField& plan_field, double mu_lower0, RunMetrics* m) {
    const double gap = lead.position_m() - s1;
    if (!lead_was_braking_ && lead.braking_started()) {
      lead_was_braking_ = true;
      segment_start_speed_mps_ = v1;
      segment_start_lead_speed_mps_ = lead.speed_mps();
      m->pre_braking_gap_m = gap;
      // Only an ego that is driving has a time gap (one stuck below V_f, e.g. after falling
      // under V_min, has none).
      m->cruise_time_gap_s = v1 > c_.vf ? gap / v1 : kNaN;
      m->friction_bound = mu_lower0;
      Attribute(s1, v1, lead, truth, plan_field, m);
    }
    if (gap < c_.gap_min) {
      m->hit = true;
      m->impact_speed_mps = v1 - lead.speed_mps();
      const double closing = std::max(0.0, m->impact_speed_mps);
      m->margin_J_per_kg =
          -(0.5 * closing * closing + gp::kGravity_mps2 * std::max(0.0, truth.At(s1)) * (c_.gap_min - gap));
      return true;
    }
    if (lead.final_speed_reached() && v1 <= lead.speed_mps() + 1e-3) {
      if (std::isnan(lead_done_time_)) lead_done_time_ = t;
      if (t - lead_done_time_ > 1.0) return true;
    } else {
      lead_done_time_ = kNaN;
    }
    return false;
  }

 private:
  // The lead's true stop point (its own simulation continued on a copy) against the stop
  // point the planner predicts now (28)-(29).
  void Attribute(double s1, double v1, const LeadVehicle& lead, const gp::FrictionProfile& truth,
                 const gp::FrictionField& plan_field, RunMetrics* m) const {
    LeadVehicle ahead = lead;
    for (long j = 0; j < c_.max_steps && !ahead.final_speed_reached(); ++j) ahead.Step(c_.dt, truth);
    const controller::StoppingRequirement req = LeadRequirement(lead);
    const controller::AvailableDistance predicted = controller::ComputeAvailableDistance(
        c_.co, plan_field, controller::EgoState{s1, v1, 0.0, false}, req);
    const double hold = controller::OcclusionHold(c_.co, req);
    const double gap_min = c_.co.standstill_gap_m;
    if (c_.co.lead_friction == controller::LeadFriction::kSharedRoad) {
      // The gap functional (S1) from the ego now: the truth with the lead's true stop
      // point against the planner's quantile with its predicted one (shared_road.h).
      const double stop = ahead.position_m();
      m->braking_work_true_J_per_kg =
          TrueWork(truth, s1, lead.position_m()) - TrueWork(truth, stop - gap_min, stop);
      m->braking_work_quantile_J_per_kg = controller::WorkQuantile(
          controller::SharedRoadGapWork(plan_field, s1, s1, lead.position_m(),
                                        lead.position_m() + predicted.lead_stopping_m, gap_min, hold)
              .total,
          c_.co.risk);
    } else {
      m->braking_work_true_J_per_kg = TrueWork(truth, s1, ahead.position_m() - gap_min);
      m->braking_work_quantile_J_per_kg =
          PlannedWorkQuantile(plan_field, s1, s1 + predicted.required_m, s1, hold, c_.co.risk);
    }
    m->friction_event = m->braking_work_true_J_per_kg < m->braking_work_quantile_J_per_kg;
  }

  const RunContext& c_;
  bool lead_was_braking_ = false;
  double lead_done_time_ = kNaN;
  double segment_start_speed_mps_ = kNaN;
  double segment_start_lead_speed_mps_ = kNaN;

 public:
  // The ego's and the lead's speeds when the lead started braking (NaN before).
  double segment_start_speed_mps() const { return segment_start_speed_mps_; }
  double segment_start_lead_speed_mps() const { return segment_start_lead_speed_mps_; }
};

// RunMetrics::margin_J_per_kg of a run that did not hit: the friction reserve over the braking
// segment, W_true − ½(V_start² − V_f²); an AEB run that ended before its segment (V_f reached
// already) keeps the whole segment's work plus what its speed is below V_f. ACC under
// shared_road: F_true − ½(V_start² − V_lead,start²), the reserve of (S1).
double SafeMargin(const RunContext& c, const RunMetrics& m, double v_start, double v_end,
                  double v_lead_start) {
  if (c.aeb && std::isnan(v_start)) v_start = v_end;
  const double v_to =
      !c.aeb && c.co.lead_friction == controller::LeadFriction::kSharedRoad ? v_lead_start : c.vf;
  const double reserve = m.braking_work_true_J_per_kg - 0.5 * (v_start * v_start - v_to * v_to);
  return std::isnan(reserve) ? std::numeric_limits<double>::infinity() : reserve;
}

// Mixture prior: every class's planning field at time t, and under estimation the class
// probabilities from each class's marginal likelihood of the observations folded so far (those
// at least estimation.freeze_margin_m behind the ego; the newest ones count once they are
// folded). Logged per update with keep_log.
void UpdateClasses(double t, double ego_m, const std::vector<EstimatedObservation>& own,
                   const PlanningFieldUpdater& stated,
                   std::vector<std::unique_ptr<PlanningFieldUpdater>>& classes,
                   const std::vector<double>& prior_weights, controller::Supervisor* supervisor,
                   bool keep_log, RunLog* log) {
  for (auto& u : classes) u->Update(t, ego_m, own);
  if (stated.on()) {
    std::vector<double> log_likelihood = {stated.log_likelihood()};
    for (const auto& u : classes) log_likelihood.push_back(u->log_likelihood());
    supervisor->SetClassWeights(gp::ClassPosterior(prior_weights, log_likelihood));
  }
  if (keep_log) log->class_probabilities.emplace_back(ego_m, supervisor->class_weights());
}

}  // namespace

ClosedLoop::ClosedLoop(const Scenario& scenario, const gp::FrictionField& field)
    : scenario_(scenario), field_(field) {
  if (scenario.controller_kind == ControllerKind::kMpc) {
    // The supervisor is updated every control_every plant steps (RunOn); it looks one such
    // period ahead when it decides to latch full braking (kAbsTight).
    controller::SupervisorOptions options = scenario.controller;
    const double dt = scenario.sim.plant_step_s;
    options.control_period_s = static_cast<double>(ControlEvery(scenario)) * dt;
    supervisor_ =
        std::make_unique<controller::Supervisor>(options, field, controller::MakeSolver(scenario.solver));
  }
  if (scenario.estimation.enabled || !scenario.reports.empty()) {
    planning_field_ = std::make_unique<gp::FrictionField>(field);
  }
  if (supervisor_ && scenario.controller.prior_model == controller::PriorModel::kMixture &&
      scenario.HasLiveAlternatives()) {
    class_prior_weights_.push_back(scenario.StatedProbability());
    for (const FrictionAlternative& a : scenario.alternatives) {
      gp::FrictionModelOptions o = field.options();
      o.envelope = gp::FrictionEnvelope{};
      o.envelope.lower = a.lower;
      o.envelope.upper = a.upper;
      class_priors_.push_back(std::make_unique<gp::FrictionField>(o));
      if (planning_field_)
        class_planning_fields_.push_back(std::make_unique<gp::FrictionField>(*class_priors_.back()));
      class_prior_weights_.push_back(a.probability);
    }
  }
}

ClosedLoop::~ClosedLoop() = default;

gp::FrictionProfile ClosedLoop::SampleTruth(std::uint64_t run_seed,
                                            const InnovationProposal* proposal) const {
  const TruthGrid truth = TruthGridOf(scenario_, TrueClassOf(scenario_, run_seed));
  if (proposal != nullptr) return truth.Realise(proposal->Draw(truth.innovations(), run_seed));
  return gp::SampleTrueFriction(truth.options, truth.start_m, truth.end_m, truth.step_m, run_seed);
}

gp::FrictionProfile ClosedLoop::TruthOf(std::uint64_t run_seed, int run_index,
                                        const InnovationProposal* proposal) const {
  if (!scenario_.MeasuredTruth()) return SampleTruth(run_seed, proposal);
  if (proposal != nullptr) {
    throw std::invalid_argument(
        "a measured truth (truth.profile_csv, truth.profiles_dir) has no random road inputs to "
        "importance-sample");
  }
  const auto& roads = *scenario_.measured_truth;
  const auto n = static_cast<long long>(roads.size());
  const long long k = ((static_cast<long long>(run_index) % n) + n) % n;
  return roads[static_cast<std::size_t>(k)].profile;
}

RunLog ClosedLoop::Run(std::uint64_t run_seed, int run_index, const RunOptions& options) {
  return RunOn(TruthOf(run_seed, run_index, options.proposal), run_seed, run_index, options);
}

RunLog ClosedLoop::RunOn(const gp::FrictionProfile& truth, std::uint64_t run_seed, int run_index,
                         const RunOptions& options) {
  const RunContext c(scenario_);
  RunLog log = StartLog(c, truth, run_seed, run_index);
  RunMetrics& m = log.metrics;
  AebEvents aeb_events(c);
  AccEvents acc_events(c);
  if (c.aeb) aeb_events.Begin(truth, field_, &m);

  VehiclePlant plant{scenario_.vehicle};  // the scenario's vehicle (scenario.vehicle, [vehicle])
  plant.Reset(scenario_.initial_position_m, scenario_.initial_speed_mps);
  LeadVehicle lead = MakeLead(c);
  if (supervisor_) supervisor_->Reset();
  const int failures_before = supervisor_ ? supervisor_->solver_failures() : 0;

  PlanningFieldUpdater planning(scenario_, field_, planning_field_.get(), truth, run_seed, &log);
  OwnEstimation own;
  if (planning.on() && scenario_.estimation.enabled) own.Start(scenario_, run_seed, plant, field_);
  if (planning.on() && supervisor_) supervisor_->SetField(planning.field());
  log.true_class = scenario_.MeasuredTruth() ? 0 : TrueClassOf(scenario_, run_seed);
  // Mixture prior: each alternative class's planning field, conditioned on the same
  // observations (the fleet reports drawn again from their own stream give the same values;
  // logged once, by the stated class's updater).
  std::vector<std::unique_ptr<PlanningFieldUpdater>> classes;
  if (!class_priors_.empty()) {
    RunLog unused;
    std::vector<const gp::FrictionField*> fields = {&planning.field()};
    for (std::size_t k = 0; k < class_priors_.size(); ++k) {
      gp::FrictionField* plan = class_planning_fields_.empty() ? nullptr : class_planning_fields_[k].get();
      classes.push_back(std::make_unique<PlanningFieldUpdater>(scenario_, *class_priors_[k], plan, truth,
                                                               run_seed, &unused));
      fields.push_back(&classes.back()->field());
    }
    supervisor_->SetClasses(std::move(fields), class_prior_weights_);
  }
  ControlStep control(c, supervisor_.get(), planning, options);

  std::vector<double> accel_series;
  accel_series.reserve(static_cast<size_t>(c.max_steps / c.log_every) + 2);
  for (long k = 0; k <= c.max_steps; ++k) {
    const double t = k * c.dt;
    const double s = plant.position_m();
    const double v = plant.speed_mps();
    if (k % c.control_every == 0) {
      planning.Update(t, s, own.observations);
      if (!classes.empty()) {
        UpdateClasses(t, s, own.observations, planning, classes, class_prior_weights_, supervisor_.get(),
                      options.keep_log, &log);
      }
      control.Update(t, plant, lead, &m, &log);
    }
    if (k % c.log_every == 0) {
      accel_series.push_back(plant.accel_mps2());
      if (options.keep_log)
        log.samples.push_back(SampleOf(t, s, v, plant, lead, truth, control.command(), c.aeb));
    }

    plant.Step(control.command(), c.dt, truth);
    if (!c.aeb) lead.Step(c.dt, truth);
    own.Step(plant, c.dt, &log);

    const double s1 = plant.position_m();
    const double v1 = plant.speed_mps();
    const bool ended =
        c.aeb ? aeb_events.Step(t, s, v, s1, v1, control.mu_lower0(), &planning, own.observations, &m, &log)
              : acc_events.Step(t, s1, v1, lead, truth, planning.field(), control.mu_lower0(), &m);
    if (ended) break;
  }

  if (!m.hit) {
    const double v_start = c.aeb ? m.pre_braking_speed_mps : acc_events.segment_start_speed_mps();
    m.margin_J_per_kg =
        SafeMargin(c, m, v_start, plant.speed_mps(), acc_events.segment_start_lead_speed_mps());
  }
  JerkMetrics(accel_series, c.log_every * c.dt, &m);
  m.solver_failures = supervisor_ ? supervisor_->solver_failures() - failures_before : 0;
  if (options.keep_log) log.true_friction = truth;
  return log;
}

}  // namespace fasp::sim
