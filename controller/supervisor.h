// Supervisory logic (§VII-D-2, Fig. 1): per control update, turns the ego (and lead or
// obstacle) state and the GP friction field into an MpcProblem — references, the
// available distance S*_eff (27)-(30), the tail chance constraint (31)-(34) or the
// in-horizon stop — solves it, and falls back to deterministic full braking
// u = −g m_lower when S*_eff is too short or the solver fails (counted, never silent).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "controller/mpc_problem.h"
#include "controller/mpc_solver.h"
#include "gp/friction_field.h"
#include "gp/friction_mixture.h"

namespace fasp::controller {

/// How the ACC constraint treats the lead's braking (m_lead of (28), §X-A):
///  - kUpper: the GP upper bound (38) over the lead's braking (the paper's worst case).
///  - kMean: the posterior mean (the paper's optimistic case).
///  - kSharedRoad: the lead brakes at the friction limit of the road the ego drives on, so
///    its braking friction cancels and the tail bound (32) becomes the chance constraint on
///    the friction under the gap (controller/shared_road.h, docs/acc_shared_road.md); the
///    lead's stop point of (28)-(29), which then only sets S* for the mode logic and the
///    place of the Δd_min window, uses the posterior mean.
enum class LeadFriction { kUpper, kMean, kSharedRoad };

/// How the controller models and uses its braking capability (the prescribed risk must
/// hold on every road, not only on the paper's). kPaper is the paper's literal scheme; the
/// others are the candidates of the calibration study (docs/calibration.md), none of them in
/// the paper:
///  - kPaper: stagewise |u_i| <= g m_lower,i (40e), tail bound (32) from the work quantile
///    of (33)-(34), full braking u = −g m_lower(s) (§VII-D-2).
///  - kAbs: as kPaper, but full braking (S*_eff below the threshold, a failed solve or a
///    certainly infeasible problem) demands abs_demand_mps2, so that the brakes saturate
///    and ABS delivers what the tyres have — the friction-limited braking a_v = −g μ̃ the
///    work relation (17)-(18) assumes. While a stop is required (obstacle or lead), the
///    first sign that the tyres cannot deliver the planned braking (ABS active while the
///    command brakes — traction control while driving does not count: the true
///    friction is below the command here, so the plan is already being lost) also switches
///    to full braking, latched until V <= V_f: the controller then brakes harder wherever
///    the road is better than its bound and recovers what the low patch cost.
///  - kPointwiseTail: tail bound V_N² <= V_f² + 2 g ∫_tail m_lower (the same pointwise
///    bound the horizon uses, so the plan is executable by the controller itself).
///  - kPointwiseTailAbs: kPointwiseTail with kAbs's full braking.
///  - kWholeStop: one chance constraint on the whole stopping work from the ego: node i
///    may brake at g m_eff,i with g m_eff,i δs = W_q(s, s+ρ_{i+1}) − W_q(s, s+ρ_i) and the
///    tail gets V_N² <= V_f² + 2 (W_q(s, s+S*_eff) − W_q(s, s+S)), where
///    W_q(a, b) = m_W − z σ_W over [a, b]; full braking as kAbs.
///  - kAbsTight: kAbs, and in a required stop before an obstacle (AEB) full braking also
///    latches as soon as the stop's own chance constraint (24)-(25) over the remaining
///    distance, from the ego to the stop point, would no longer hold at the next control
///    update once the brakes' lag is paid:
///        ½ (V'² − V_f²) + L_lag(V', a_v) >= W_q(s', s + S*_eff),
///    with (s', V') the state one control period ahead at the current a_v (no extra
///    braking assumed) and L_lag the friction work the road offers but the brakes do
///    not use while a_v rises from its present value to the friction limit under the
///    full-braking demand through the first-order lag (3) with τ_av (see StopLagLoss).
///    The MPC's plan brakes at g m_lower in the horizon and puts off the rest; kAbs's
///    hits on long-ℓ roads come from the stop being decided where ABS happens to fire —
///    where the truth is low, which on a correlated road means low ahead too. Latching
///    where the constraint becomes tight (a point the plan fixes, not the road) makes a
///    hit imply W_true(s_t, stop) < W_q(s_t, stop), of probability <= α
///    (docs/calibration.md).
///  - kAbsFull: kAbs, and a required stop before an obstacle (AEB) is braked fully from
///    its first control update: the demand abs_demand_mps2 with ABS until V <= V_f. The
///    plan before the stop is the paper's; the stop then brakes at the friction limit
///    from the braking point on, so a hit needs W_true(s_b, stop) below the kinetic energy
///    to shed plus what the stop loses (the lag, ABS below the peak): close to the event
///    the chance constraint (25) bounds by α at s_b when the cruise plan was made for the
///    stop's distance, whatever the road does after s_b (docs/calibration.md).
///  - kFullStop: the stop kAbsFull executes, and a plan made for it. A required stop before
///    an obstacle is braked fully (ABS) from its first control update, and before it (the
///    constant-distance requirement of the cruise) every node of the plan, and the tail,
///    keeps the speed at or below the largest one from which that stop meets the chance
///    constraint (25) over S*_eff from the node:
///        ½ (V_i² − V_f²) + (c_lag + T d) V_i <= W_q(s_i, s_i + S*_eff),
///    with T d V_i the work of the road driven before the stop is noticed (up to one
///    control period T after it is required) and c_lag V_i the lag loss L_lag(V_i, a_cmax)
///    (StopLagLoss, linear in V, with the comfort acceleration a_cmax as the worst cruising
///    a_v). Both losses happen on the stop's first metres (V̄ (T + t*), V̄ the node's speed
///    cap, t* the lag's rise time) and are taken at the deceleration d there on the design
///    point of the chance constraint — the road whose stop work is exactly W_q:
///    E[W_first | W = W_q] / length, from the variances of the stop, its first metres and
///    the rest. The node bound is the box (40c),
///    the tail V_N² <= V_max,N²; (40d)-(40e) stay. A hit then needs the true work of the stop
///    below its α-quantile, so the plan spends the risk on speed instead of on a gentle
///    stop. Lead requirements (ACC) are planned and braked as kAbs.
enum class BrakingModel {
  kPaper,
  kAbs,
  kPointwiseTail,
  kPointwiseTailAbs,
  kWholeStop,
  kAbsTight,
  kAbsFull,
  kFullStop
};
/// Every BrakingModel, in declaration order (the one list commands and the schema offer).
inline constexpr BrakingModel kBrakingModels[] = {
    BrakingModel::kPaper,         BrakingModel::kAbs,
    BrakingModel::kPointwiseTail, BrakingModel::kPointwiseTailAbs,
    BrakingModel::kWholeStop,     BrakingModel::kAbsTight,
    BrakingModel::kAbsFull,       BrakingModel::kFullStop};
/// "paper", "abs", "pointwise_tail", "pointwise_tail_abs", "whole_stop", "abs_tight", "abs_full",
/// "full_stop".
std::string_view ToString(BrakingModel model);
/// Whether the model's full braking demands abs_demand_mps2 (ABS, the friction limit) rather
/// than −g m_lower: every model but kPaper and kPointwiseTail.
bool BrakesAtFrictionLimit(BrakingModel model);
/// Inverse of ToString; false when the name is unknown.
bool ParseBrakingModel(std::string_view name, BrakingModel* model);

/// Which friction the planner takes its quantiles from (paper §XI-f, docs/misclassification.md):
///  - kStated: the stated class's GP alone (the paper: the classifier is right).
///  - kMixture: the mixture Σ_k p_k GP_k of the stated class and the alternatives the scenario
///    gives (Supervisor::SetClasses); every quantile of a friction work or a friction is the
///    mixture's (gp/friction_mixture.h).
enum class PriorModel { kStated, kMixture };
inline constexpr PriorModel kPriorModels[] = {PriorModel::kStated, PriorModel::kMixture};
/// "stated", "mixture".
std::string_view ToString(PriorModel model);

struct SupervisorOptions {
  /// α_T (eqs. 32, 37-38) in (0, 1).
  double risk = 0.10;
  /// S (§IX) [m]. > 0.
  double horizon_m = 10.0;
  /// N; δs = horizon_m / intervals (§IX: δs = 0.5 m). >= 2.
  int intervals = 20;
  /// V_f (§IX: 5 km/h) [m/s]. > 0.
  double target_speed_mps = 5.0 / 3.6;
  /// V_ref (§IX, §X: 70 km/h) [m/s]. > 0. Written as the scenario reader converts km/h
  /// (kph · (1 / 3.6)), which for 70 is 1 ulp above 70 / 3.6.
  double ref_speed_mps = 70.0 * (1.0 / 3.6);
  /// V_max,i = V_ref + offset (eq. 39; assumption, not given) [m/s]. > 0.
  double max_speed_offset_mps = 10.0 / 3.6;
  /// V_min (eq. 39; assumption) [m/s]. > 0, < target_speed_mps.
  double min_speed_mps = 0.5;
  /// a_cmax (eq. 35, §VII-D-1) [m/s²].
  double comfort_accel_mps2 = 2.0;
  MpcWeights weights;
  /// τ_av (eq. 3) [s]. > 0. Assumption: the paper gives no τ_av; the evaluation plant's
  /// brake-actuator time constant (sim::VehicleParams::actuator_time_constant_s of the
  /// built-in vehicle, 0.15 s), which is also what a scenario file gets when it omits
  /// controller.lag_s (tests/sim/options_schema_test.cpp checks the two agree).
  double lag_s = 0.15;
  /// k_d (eq. 3) [1/m]. >= 0. Assumption: the paper gives no k_d; the built-in vehicle's
  /// ½ ρ c_d A / m = ½ · 1.2 kg/m³ · 0.86 m² / 2100 kg ≈ 2.457e-4 (sim::VehicleParams::
  /// drag_per_m(), checked equal by the same test). The paper's scenario files set 2.46e-4,
  /// this value rounded to three digits.
  double drag_per_m = 0.5 * 1.2 * 0.86 / 2100.0;
  /// ΔS_act = V τ_av when true, 0 when false (eq. 30; §IX, Table II: false).
  bool actuator_buffer = false;
  /// Full braking when S*_eff < this (§VII-D-2: 10 m) [m].
  double full_braking_below_m = 10.0;
  /// Δd_min (eqs. 27, 29, 41; assumption in ACC) [m]. >= 0.
  double standstill_gap_m = 0.0;
  /// m_lead for (28): GP upper bound (38), posterior mean, or the shared-road gap
  /// constraint (see LeadFriction).
  LeadFriction lead_friction = LeadFriction::kUpper;
  /// Occlusion (§X-A): friction known only up to the lead; held beyond it.
  bool occlusion = false;
  /// Grid step for inverting the cumulative lead friction work (28) [m]. > 0.
  double lead_grid_step_m = 0.25;
  /// Skip the solve when the problem is certainly infeasible (see Supervisor): the
  /// full-braking rollout u_i = −g m_lower,i, which gives the lowest reachable speeds while
  /// the vehicle decelerates, still misses the terminal condition. Saves the solver's slow
  /// infeasibility detection (~40 Ipopt iterations, restoration phase); the command is the
  /// same full-braking fallback. Assumption (implementation choice, not in the paper).
  bool skip_certainly_infeasible = true;
  /// See PriorModel. Without classes given (Supervisor::SetClasses) both are the stated class.
  PriorModel prior_model = PriorModel::kStated;
  /// See BrakingModel. The struct default is the paper's scheme; scenario files default to
  /// the calibrated design (sim/scenario/scenario.cpp).
  BrakingModel braking_model = BrakingModel::kPaper;
  /// Deceleration demanded by full braking under the ABS models [m/s²]. > 0. Assumption:
  /// 12 m/s² (≈ 1.2 g), above the friction limit of any road in the envelopes used, so the
  /// brakes saturate and ABS limits the deceleration to what the tyres can transmit (as a
  /// production AEB requests full brake pressure).
  double abs_demand_mps2 = 12.0;
  /// Time between two Update calls [s]. > 0. kAbsTight looks one period ahead (a latch
  /// decided now acts now; one not decided waits a period). Not a file key: the closed
  /// loop sets it from sim.control_rate_hz and the plant step (sim::ClosedLoop). The
  /// default is the default 20 Hz.
  double control_period_s = 0.05;
  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// L_lag of kAbsTight [J/kg]: the friction work lost while the deceleration d = −a_v rises
/// from d0 = −accel_mps2 to the friction limit limit_mps2 under the demand demand_mps2
/// through the first-order lag (3), ḋ = (demand − d)/τ, at the speed speed_mps held (an
/// upper bound: the speed only falls during the rise). With t* = τ ln((D − d0)/(D − d_lim))
/// the time to reach the limit, L = V ∫_0^t* (d_lim − d) dt = V ((d_lim − D) t* + τ (d_lim − d0)).
/// 0 when d0 >= limit. When the demand does not exceed the limit the deceleration tends
/// to the demand and the loss against it is V τ (D − d0) (the limit t* → ∞ of the same
/// integral with d_lim = D); callers then credit at most D per metre.
double StopLagLoss(double speed_mps, double accel_mps2, double limit_mps2, double demand_mps2, double lag_s);

/// The parts of problem (40) the options fix, the same at every update: N, δs = S/N, g,
/// k_d, τ_av, a_cmax, V_min, the weights, and per node V_ref,i = ref_speed_mps and
/// V_max,i = V_ref + max_speed_offset_mps (eq. 39). The Supervisor's problem starts from
/// it; so do the closed-loop problem sequences of the tests and benches.
void ConfigureProblem(const SupervisorOptions& options, MpcProblem* problem);

struct EgoState {
  double position_m = 0.0;
  double speed_mps = 0.0;
  /// a_v, the model's acceleration state (x_init of (40g)).
  double accel_mps2 = 0.0;
  /// The vehicle's ABS is regulating a wheel: the tyres cannot deliver the current demand,
  /// i.e. the true friction here is below the commanded deceleration (a CAN signal of
  /// every ABS-equipped car; used by the ABS braking models only).
  bool abs_active = false;
};

/// Where the available distance S* comes from (§VII-A).
struct StoppingRequirement {
  enum class Kind {
    kConstantDistance,  // S* given directly (cruise phase of §IX)
    kObstacle,          // S* = (s_obs − s) − Δd_min (27)
    kLead,              // S* = (s_lead + S_lead − s) − Δd_min (28)-(29)
  };
  Kind kind = Kind::kConstantDistance;
  double distance_m = 30.0;
  double obstacle_m = 0.0;
  double lead_position_m = 0.0;
  double lead_speed_mps = 0.0;
};

enum class ControlMode { kTail, kInHorizonStop, kFullBraking };
/// "tail", "in_horizon_stop", "full_braking".
std::string_view ToString(ControlMode mode);

struct TailStats {
  bool active = false;
  double from_m = 0.0;  // road position s + S
  double to_m = 0.0;    // road position s + S*_eff
  gp::WorkStats work;
  /// Right side of (32) [m²/s²]; below V_min² the problem is infeasible.
  double terminal_speed_sq_bound = 0.0;
  /// sqrt of the right side of (32), or NaN when it is negative [m/s].
  double terminal_speed_bound_mps = 0.0;
};

struct ControlOutput {
  double command_mps2 = 0.0;
  ControlMode mode = ControlMode::kTail;
  bool fallback = false;  // full braking because the solver failed
  bool solved = false;    // an MPC solve happened this update
  /// Fallback without a solve: the problem was certainly infeasible (status kInfeasible).
  bool skipped_infeasible = false;
  SolveStatus status = SolveStatus::kSuccess;
  double available_distance_m = 0.0;  // S*_eff
  double required_distance_m = 0.0;   // S* before the actuator buffer (27)/(29)
  double lead_stopping_m = 0.0;       // S_lead (28), ACC only
  /// kInHorizonStop: node index of ρ* (nearest node to S*_eff).
  int stop_node = 0;
  TailStats tail;
};

/// The supervisor (§VII-D-2). Per Update:
///  1. S* from the requirement ((27), (28)-(29), or the given constant), S*_eff (30).
///  2. Per node ρ_i = i δs: V_ref,i = ref_speed, V_max,i = V_ref + max_speed_offset,
///     m_lower,i = max(0, field.Lower(s + ρ_i, ego = s, risk, hold)), hold = lead position
///     with occlusion in ACC (else none). A negative lower bound (large σ) is clamped at 0:
///     no braking can then be guaranteed there and (40e) pins u_i = 0.
///  3. Mode: full braking when S*_eff < full_braking_below_m or V < V_min (the spatial
///     model (6) is singular at V = 0); in-horizon stop V(ρ*) <= V_f at the nearest node
///     when S*_eff <= S; else the tail bound (32).
///  4. Full braking (deterministic, no solve): u = −g m_lower(s) while V > V_f, then u = 0
///     (μ_envL(s) stands in for a non-finite m_lower(s), so it never commands NaN),
///     i.e. the vehicle holds V_f instead of stopping (the spatial MPC cannot represent
///     standstill and V_f is the target of (19)); the MPC resumes as soon as S*_eff >= 10 m.
///  5. Otherwise solve (40) warm-started from the previous plan shifted by the distance
///     travelled (linear interpolation in ρ). Any non-success status or non-finite
///     value → the same full-braking command, output.fallback = true, solver_failures()++.
///     An infeasible tail bound (right side < V_min²) is still passed to the solver,
///     which must report the failure. With skip_certainly_infeasible, a problem whose
///     full-braking rollout (RK4 of (6) with u_i = −g m_lower,i from x_init, a_v,i
///     projected onto the (40d) limit −max(a_cmax, g m_lower,i)) decelerates
///     monotonically, stays above V_min and still misses the terminal condition by more
///     than 1e-3 m²/s² (tail) or 1e-3 m/s (in-horizon stop) is not solved: it falls back
///     directly (output.skipped_infeasible, infeasible_skips()++, status kInfeasible).
///     While braking, lower u gives lower a_v and lower V at every time, and V decreasing
///     then gives lower V at every position, so no feasible plan can do better.
///     The warm start is the last successful plan (kept across fallbacks) shifted by the
///     distance travelled since it was computed, if less than S.
/// x_init's a_v is clamped to ±max(a_cmax, g m_lower,0): (40d) at node 0 reads
/// |a_v,0| <= a_cmax + (g m_lower,0 − a_cmax) ε_0 with ε_0 in [0, 1], which no ε_0 can
/// satisfy beyond that value, and the plant's measured acceleration can momentarily
/// exceed it (ABS cycling, friction above the lower bound, lag).
/// Steady state allocates nothing (vectors are reused); the GP queries may.
class Supervisor {
 public:
  Supervisor(SupervisorOptions options, const gp::FrictionField& field, std::unique_ptr<MpcSolver> solver);
  ~Supervisor();

  /// One control update. The returned reference, problem() and plan() stay valid until
  /// the next call.
  const ControlOutput& Update(const EgoState& ego, const StoppingRequirement& requirement);
  /// Forget the warm start (new run).
  void Reset();

  const MpcProblem& problem() const { return problem_; }
  const MpcSolution& plan() const { return solution_; }
  const SupervisorOptions& options() const { return options_; }
  /// The friction field the next updates plan with (closed-loop estimation: the
  /// posterior (16) conditioned on the observations so far). Must outlive its use.
  void SetField(const gp::FrictionField& field) { field_ = &field; }
  const gp::FrictionField& field() const { return *field_; }
  /// The classes of a mixture prior (PriorModel::kMixture, docs/misclassification.md): one
  /// field per class, fields[0] the stated class's (SetField's field is used in its place, so
  /// that estimation conditions it), and their probabilities. Under kStated, or when the
  /// stated class is the only one of nonzero weight, the planner is the stated class's, bit
  /// for bit; when another class is the only one left, it is that class's. The
  /// fields must outlive their use.
  void SetClasses(std::vector<const gp::FrictionField*> fields, std::vector<double> weights);
  /// New probabilities for the classes of SetClasses (the class posterior under estimation).
  void SetClassWeights(std::vector<double> weights);
  const std::vector<double>& class_weights() const { return class_weights_; }
  /// Whether the quantiles are the mixture's.
  bool mixture() const { return mixture_; }
  int solver_failures() const { return solver_failures_; }
  /// Updates that fell back because the problem was certainly infeasible (no solve).
  int infeasible_skips() const { return infeasible_skips_; }
  /// kAbsTight: updates that latched full braking because the stop's chance constraint
  /// became tight (StopConstraintTight), counted over the supervisor's life.
  int tight_latches() const { return tight_latches_; }

 private:
  SupervisorOptions options_;
  const gp::FrictionField* field_;
  std::unique_ptr<MpcSolver> solver_;
  MpcProblem problem_;
  MpcSolution solution_;
  MpcSolution warm_;
  bool have_warm_ = false;
  double warm_position_m_ = 0.0;  // ego position of the solution held in solution_
  void FullBrakingCommand(double speed_mps, double position_m);
  bool UsesAbs() const;
  bool abs_latched_ = false;  // ABS models: full braking latched until V <= V_f
  // kAbsTight: the stop's chance constraint over the remaining distance is (about to be)
  // tight, see BrakingModel.
  bool StopConstraintTight(const EgoState& ego, double available_m, double hold) const;
  // W_q(a, b) = m_W − z_{1−α} σ_W over [a, b] (25) [J/kg]; 0 when b <= a.
  double WorkQuantile(double ego_m, double from_m, double to_m, double hold) const;
  // kFullStop: the largest V with ½(V² − V_f²) + (c_lag + T d) V <= W_q(from, to), d the
  // design point's deceleration over the stop's first metres (see BrakingModel), 0 when
  // no speed meets it [m/s]. `work`, when given, receives the stop's work statistics.
  double FullStopSpeedLimit(double ego_m, double from_m, double to_m, double speed_cap_mps, double hold,
                            gp::WorkStats* work = nullptr) const;
  // Mixture prior: the classes' posteriors at this update's (ego, hold), their mixture work
  // quantile over [from, to] (each class's work in `works` when given) and pointwise lower
  // quantile (37). Tolerances: far below what a plan resolves.
  static constexpr double kWorkTolerance_J_per_kg = 1e-9;
  static constexpr double kFrictionTolerance = 1e-12;
  // The classes whose share of the tail at the mixture quantile K is at least this fraction of
  // α give the design-point deceleration of kFullStop under a mixture.
  static constexpr double kTailShare = 0.01;
  void PrepareClasses(double ego_m, double hold);
  double MixtureWorkQuantile(double from_m, double to_m, std::vector<gp::WorkStats>* works) const;
  double MixtureLower(double s_m) const;
  double MixtureFullStopSpeedLimit(double from_m, double to_m, double speed_cap_mps,
                                   gp::WorkStats* work) const;
  // kFullStop's parts: the stop's first metres where the losses happen, and the largest V with
  // ½(V² − V_f²) + (c_lag + T d) V <= W_q at the design-point deceleration d.
  double StopRampLength(double quantile, double from_m, double to_m, double speed_cap_mps) const;
  double FullStopSpeedFor(double quantile, double limit) const;
  std::vector<const gp::FrictionField*> class_fields_;
  std::vector<double> class_weights_;
  bool mixture_ = false;
  std::vector<gp::PlanningPosterior> class_posteriors_;
  mutable std::vector<gp::MixtureComponent> mixture_scratch_;
  // g ∫_a^b max(0, m_lower) [J/kg].
  double PointwiseLowerIntegral(double ego_m, double from_m, double to_m, double hold) const;
  ControlOutput output_;
  int solver_failures_ = 0;
  int infeasible_skips_ = 0;
  int tight_latches_ = 0;
  MpcSolution last_good_;  // last successful plan (warm-start source)
  bool CertainlyInfeasible() const;
};

}  // namespace fasp::controller
