// The field list of every scenario table (see scenario_schema.h). Each entry: the key in the
// file, the member it fills, its unit, default and range, and the two documentation
// columns (meaning; paper reference or assumption with its reason).
//
// Adding a key: one push_back in its table's function below (Number/Integer/Boolean/String/
// Choices with the member path, .Default(...) or .DefaultOf(...), .Doc(meaning, paper)); a new
// table: a function returning its TableSchema, listed in MakeTables(), with a marked block in
// docs/scenarios.md. Then `fasp keys --update-doc docs/scenarios.md`. The reader, the
// reports' parameters, `fasp keys` and the defaults test pick it up; a rule between keys goes
// in the table's `rules`. Arrays of tables ([[friction.transitions]]) have their own element
// lists (TransitionFields) and a few lines in the reader's ReadTable.
#include "sim/scenario/scenario_schema.h"

#include <cstdio>
#include <limits>
#include <stdexcept>

#include "controller/mpc_problem.h"
#include "controller/rss_baseline.h"
#include "controller/solver_factory.h"
#include "controller/supervisor.h"

namespace fasp::sim::schema {
namespace {

using S = Scenario;
using controller::SupervisorOptions;

std::string G3(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

// The choices of an enum key: every value of `all` by its name (ToString).
template <class Enum, std::size_t n>
std::vector<Choice> NamesOf(const Enum (&all)[n]) {
  std::vector<Choice> c;
  for (Enum e : all) c.push_back({std::string(ToString(e)), static_cast<int>(e)});
  return c;
}

TableSchema ScenarioTable() {
  TableSchema t{"scenario", true, {}, {}, {}, {}};
  auto& f = t.fields;
  f.push_back(String<S>("name", &S::name).Doc("Title shown in reports, tables and progress lines", "–"));
  f.push_back(String<S>("description", &S::description).Default(std::string()).Doc("Free text", "–"));
  f.push_back(
      Choices<S>("mode", NamesOf(results::kModes), &S::mode)
          .Doc(
              "`\"aeb\"`: stop before a point (obstacle). `\"acc\"`: follow a lead vehicle that brakes. Only "
              "the available distance S* changes between the two",
              "§VII-A; AEB §IX, ACC §X"));
  f.push_back(Number<S>("initial_speed_kph", "km/h", Open(0.0, 400.0), &S::initial_speed_mps)
                  .Scale(kKph)
                  .Doc("V_0, the ego's initial speed", "V_0 (Table V); 60 km/h in §IX, 70 km/h in §X"));
  f.push_back(
      Number<S>("initial_position_m", "m", Position(), &S::initial_position_m)
          .Default(0.0)
          .RangeNote("(±1000 km; assumption: beyond, runs hang in the GP integrals)")
          .Doc("The ego's initial position s along the road",
               "assumption: the paper's positions (50 m, 80 m, 175 m) are measured from the ego's start"));
  f.push_back(
      String<S>("vehicle", &S::vehicle_name)
          .Default(std::string())
          .DefaultNote("none: the built-in vehicle, whose values `assets/vehicles/suv.toml` repeats")
          .RangeNote(
              "a name (`\"suv\"`, `\"sedan\"`, `\"van\"`: `<name>.toml` in `vehicles/` or `../vehicles/` "
              "next to the file, then in the shipped `assets/vehicles/`) or a path ending in `.toml`, "
              "relative to the file")
          .Doc("The vehicle file of the evaluation plant (next section). Keys of this file's `[vehicle]` "
               "table override the vehicle file's",
               "§II-C: the paper's vehicle is a compact electric SUV (Volvo EX40)"));
  return t;
}

TableSchema FrictionTable() {
  using gp::FrictionModelOptions;
  TableSchema t{"friction", true, {}, {}, {}, {}};
  auto& f = t.fields;
  f.push_back(Number<S>("lower", "–", Open(0.0, 10.0), &S::friction, &FrictionModelOptions::envelope,
                        &gp::FrictionEnvelope::lower)
                  .RangeNote(", and `lower <= upper`")
                  .Doc("μ_envL, the lower envelope at the road start, before the first transition",
                       "§V-A, (8)-(9); 0.6 on damp asphalt (§IX), 0.3 on snow (§X: 0.4 ± 0.1)"));
  f.push_back(Number<S>("upper", "–", Open(0.0, 10.0), &S::friction, &FrictionModelOptions::envelope,
                        &gp::FrictionEnvelope::upper)
                  .Doc("μ_envU, the upper envelope at the road start", "§V-A, (8)-(9); 1.0 (§IX), 0.5 (§X)"));
  f.push_back(Number<S>("confidence_level", "–", Closed(kMinRisk, 1.0 - kMinRisk), &S::friction,
                        &FrictionModelOptions::confidence_level)
                  .Default(0.95)
                  .RangeText("[1e-12, 1 − 1e-12]")
                  .RangeNote("(so that (1 + c)/2 stays inside (0.5, 1) in double precision)")
                  .Doc("c, the two-sided probability that the envelope covers the true friction. Gives "
                       "a0 = h / z_{(1+c)/2}",
                       "(10), §V-A: 95 %, i.e. z_0.975"));
  f.push_back(
      Number<S>("length_scale_m", "m", Positive(), &S::friction, &FrictionModelOptions::length_scale_m)
          .Default(15.0)
          .Doc("ℓ, the Matérn-3/2 length scale. Has no effect when `spatially_uniform = true`",
               "(14), §V-B-c: ℓ = 15 m"));
  f.push_back(
      Boolean<S>("spatially_uniform", &S::friction, &FrictionModelOptions::spatially_uniform)
          .Default(false)
          .Doc("`true`: k0 ≡ 1, so friction is one random value for the whole road (fully correlated). "
               "`false`: the Matérn-3/2 field",
               "§IX (uniform), §X (spatially varying)"));
  f.push_back(
      String<S>("observations_csv", &S::observations_csv)
          .Default(std::string())
          .DefaultNote("none")
          .RangeNote("a path relative to the file that writes it; a header line `at_m,mu,noise_std` or "
                     "`at_m,mu,noise_std,age_s` (any order), one observation per line, `#` comments; each "
                     "value in the range of the same key in `[[friction.observations]]` "
                     "(`[[friction.reports]]` with `age_s`)")
          .ListedWhen([](const S& s) { return !s.observations_csv.empty(); })
          .Doc("A CSV file of observations, for thousands of them. Without an `age_s` column each row is one "
               "`[[friction.observations]]` entry, with it one `[[friction.reports]]` entry with `mu` given "
               "(its noise grows with age); the rows follow the entries the TOML file writes. The results "
               "are those of the same entries written in TOML; the summaries name the file instead of "
               "listing its rows, and its content hash is part of the scenario's",
               "(16), §V-B-a (\"cloud data\"); issue 28 §3"));
  t.arrays = {
      {"transitions",
       "| `transitions` | Written as `[[friction.transitions]]`: sigmoid steps of both envelopes (next "
       "table) | "
       "– | none | any number of entries, `at_m` strictly increasing | §V-A (double-sigmoid fit) |"},
      {"observations",
       "| `observations` | Written as `[[friction.observations]]`: point measurements of friction for the "
       "posterior (16) | – | none | any number of entries | (16), §V-B-a |"},
      {"reports",
       "| `reports` | Written as `[[friction.reports]]`: fleet/cloud observations of the road ahead whose "
       "noise "
       "grows with age (issue 17 §3, below) | – | none | any number of entries | (16), §V-B-a (\"cloud "
       "data\") |"},
      {"alternatives",
       "| `alternatives` | Written as `[[friction.alternatives]]`: classes the road may be instead of the "
       "stated "
       "one, with their probabilities (below; [misclassification.md](misclassification.md)) | – | none | any "
       "number of entries, probabilities summing to at most 1 | §XI-f (misclassification) |"}};
  t.rules = [](const S& s, const RuleContext& ctx) {
    const auto& e = s.friction.envelope;
    if (e.lower > e.upper) {
      ctx.AtKey("friction.lower", "lower " + FormatNumber(e.lower) + " must be <= upper " +
                                      FormatNumber(e.upper) + " (0 < lower <= upper)");
    }
    double prev = -kInf;
    for (size_t i = 0; i < e.steps.size(); ++i) {
      const std::string prefix = "friction.transitions[" + std::to_string(i) + "]";
      const gp::EnvelopeStep& st = e.steps[i];
      if (st.lower > st.upper) {
        ctx.AtKey(prefix + ".lower",
                  "lower " + FormatNumber(st.lower) + " must be <= upper " + FormatNumber(st.upper));
      }
      if (!(st.at_m > prev)) {
        ctx.AtKey(prefix + ".at_m", "transitions must have increasing at_m: " + FormatNumber(st.at_m) +
                                        " is not greater than the previous " + FormatNumber(prev));
      }
      prev = st.at_m;
    }
    double total = 0.0;
    for (size_t i = 0; i < s.alternatives.size(); ++i) {
      const std::string prefix = "friction.alternatives[" + std::to_string(i) + "]";
      const FrictionAlternative& a = s.alternatives[i];
      if (a.lower > a.upper) {
        ctx.AtKey(prefix + ".lower",
                  "lower " + FormatNumber(a.lower) + " must be <= upper " + FormatNumber(a.upper));
      }
      total += a.probability;
      if (total > 1.0 + 1e-12) {
        ctx.AtKey(prefix + ".probability",
                  "the alternatives' probabilities sum to " + FormatNumber(total) +
                      " by this entry; allowed: at most 1 (the stated class keeps 1 − the sum)");
      }
    }
  };
  return t;
}

TableSchema CameraTable() {
  using gp::CameraConfidence;
  using gp::FrictionModelOptions;
  TableSchema t{"camera", false, {}, {}, {}, {}};
  t.fields.push_back(
      Number<S>("view_distance_m", "m", Positive(), &S::friction, &FrictionModelOptions::camera,
                &CameraConfidence::view_distance_m)
          .Default(100.0)
          .Doc("S_view, the camera's view distance",
               "(11); assumption: the paper gives no S_view, and 100 m is a typical camera range. It "
               "has no effect when `confidence_at_view = 1`"));
  t.fields.push_back(Number<S>("confidence_at_view", "–", OpenClosed(0.0, 1.0), &S::friction,
                               &FrictionModelOptions::camera, &CameraConfidence::confidence_at_view)
                         .Default(1.0)
                         .Doc("c_view, the confidence at S_view, held beyond. 1.0 means no degradation",
                              "(11); 1.0 in §IX; Table II (§X-A) uses 1.0 and 0.6"));
  return t;
}

TableSchema ControllerTable() {
  using controller::MpcWeights;
  TableSchema t{"controller", false, {}, {}, {}, {}};
  auto& f = t.fields;
  f.push_back(
      Choices<S>("kind", NamesOf(results::kControllerKinds), &S::controller_kind)
          .Default(std::string("mpc"))
          .Doc("`\"mpc\"`: the chance-constrained MPC (40) under the supervisory logic. `\"rss_baseline\"`: "
               "the rule-based baseline (41)-(44)",
               "§VII, §VIII; Table IV compares the two"));
  {
    Field<S> solver = String<S>("solver", &S::solver);
    solver.type = Type::kChoice;
    for (const controller::SolverBackendName& b : controller::kSolverBackends) {
      solver.choices.push_back({std::string(b.name), static_cast<int>(b.backend)});
    }
    f.push_back(
        std::move(solver)
            .Default(std::string("fast"))
            .Doc("MPC backend. `\"ipopt\"`: Ipopt interior point. `\"fast\"`: the project's Riccati-based "
                 "interior-point backend (`controller/fast_solver.h`). `fasp mc --solver` overrides it",
                 "§IX: CasADi + IPOPT [22]; `\"fast\"` is the project's own (not in the paper)"));
  }
  // Below kMinRisk, 1 − risk rounds (to a multiple of 2^-53) so coarsely that z_{1−risk}
  // is no longer the quantile asked for (1e-320 even rounds to 1: z = inf).
  f.push_back(
      Number<S>("risk", "–", ClosedOpen(kMinRisk, 1.0), &S::controller, &SupervisorOptions::risk)
          .Default(0.10)
          .RangeNote("(assumption: below 1e-12, 1 − α is too coarse in double precision for z_{1−α}; 1e-320 "
                     "gave z = ∞)")
          .Doc("α_T, the risk of the terminal chance constraint (32)/(40f) and of the bounds m_lower (37) "
               "and m_upper (38)",
               "(32), (37)-(38); Table I sweeps 1 %, 5 %, 10 %, 50 %, 99 % (§IX); 10 % in §X"));
  f.push_back(Number<S>("horizon_m", "m", Positive(), &S::controller, &SupervisorOptions::horizon_m)
                  .Default(10.0)
                  .Doc("S, the length of the MPC's spatial horizon", "§VII-C, §IX, §X: S = 10 m"));
  f.push_back(Integer<S>("intervals", 2, 400, &S::controller, &SupervisorOptions::intervals)
                  .Default(20LL)
                  .Doc("N, the number of spatial intervals. δs = `horizon_m` / `intervals`",
                       "§VII-D; §IX: δs = 0.5 m, so N = 20"));
  f.push_back(
      Number<S>("target_speed_kph", "km/h", Positive(), &S::controller, &SupervisorOptions::target_speed_mps)
          .Scale(kKph)
          .Default(5.0)
          .Doc("V_f, the target terminal speed. In ACC it is also the speed at which the lead ends its "
               "braking",
               "(19), (32); §IX, §X: 5 km/h"));
  f.push_back(
      Number<S>("ref_speed_kph", "km/h", Open(0.0, 400.0), &S::controller, &SupervisorOptions::ref_speed_mps)
          .Scale(kKph)
          .Default(70.0)
          .Doc("V_ref, the reference speed", "(40a); §IX, §X: 70 km/h"));
  f.push_back(Number<S>("max_speed_offset_kph", "km/h", Positive(), &S::controller,
                        &SupervisorOptions::max_speed_offset_mps)
                  .Scale(kKph)
                  .Default(10.0)
                  .Doc("Gives V_max,i = V_ref,i + offset in (39)/(40c)",
                       "(39); assumption: (39) needs V_max > V_ref, and the paper gives no value"));
  f.push_back(
      Number<S>("min_speed_kph", "km/h", Positive(), &S::controller, &SupervisorOptions::min_speed_mps)
          .Scale(kKph)
          .Default(1.8)
          .DefaultNote("1.8 (0.5 m/s)")
          .RangeNote(", and `< target_speed_kph`")
          .Doc("V_min in (39)/(40c). It keeps the spatial-domain model away from its 1/V singularity",
               "(39), §II-B-c; assumption: the paper gives no value, and 0.5 m/s is below V_f"));
  f.push_back(Number<S>("comfort_accel_mps2", "m/s²", Positive(), &S::controller,
                        &SupervisorOptions::comfort_accel_mps2)
                  .Default(2.0)
                  .Doc("a_cmax, the comfort acceleration limit of the blended constraint (35)/(40d)",
                       "(35), §VII-D-1: 2 m/s²"));
  f.push_back(Number<S>("speed_weight", "–", NonNegative(), &S::controller, &SupervisorOptions::weights,
                        &MpcWeights::speed)
                  .Default(1.0)
                  .Doc("W_V, the weight on speed tracking in (40a)", "(40a), §IX: W_V = 1"));
  f.push_back(Number<S>("input_weight", "–", NonNegative(), &S::controller, &SupervisorOptions::weights,
                        &MpcWeights::input)
                  .Default(0.25)
                  .Doc("W_U, the weight on control effort in (40a)", "(40a), §IX: W_U = 0.25"));
  f.push_back(Number<S>("slack_weight", "–", NonNegative(), &S::controller, &SupervisorOptions::weights,
                        &MpcWeights::slack)
                  .Default(10.0)
                  .Doc("W_a, the weight on the comfort slack ε_a in (40a)", "(40a), §IX: W_a = 10"));
  f.push_back(Number<S>("jerk_weight", "–", NonNegative(), &S::controller, &SupervisorOptions::weights,
                        &MpcWeights::jerk)
                  .DefaultOf(
                      [](const S& s) {
                        const double ds = s.controller.horizon_m / s.controller.intervals;
                        return Value(10.0 * ds * ds);
                      },
                      "10 · δs², where δs = `horizon_m`/`intervals` of this file (2.5 with the defaults)")
                  .Doc("W_j, the weight on the jerk regularisation in (40a)", "(40a), §IX: W_j = 10 δs²"));
  f.push_back(
      Number<S>("lag_s", "s", Positive(), &S::controller, &SupervisorOptions::lag_s)
          .DefaultOf([](const S& s) { return Value(s.vehicle.actuator_time_constant_s); },
                     "`vehicle.actuator_time_constant_s` (0.15 for the built-in vehicle)")
          .RangeNote("; with `controller.kind = \"mpc\"` [δs/(2.785 V_f), inf) (0.129 s for δs = 0.5 m, "
                     "V_f = 5 km/h), and also [`plant_step_s`/2.785, inf) in ACC (0.36 ms); see below")
          .Doc("τ_av, the actuator lag of the prediction model (3). It also sets the buffer ΔS_act = V τ_av "
               "(30) when `actuator_buffer = true`, the term V τ_av of the baseline (41), and the lag of the "
               "lead vehicle's particle model (3) in ACC",
               "(3), (30), (41); assumption: the paper gives no τ_av, so the vehicle's brake-actuator time "
               "constant is used; the paper's files set 0.15 s"));
  f.push_back(
      Number<S>("drag_per_m", "1/m", NonNegative(), &S::controller, &SupervisorOptions::drag_per_m)
          .DefaultOf([](const S& s) { return Value(s.vehicle.drag_per_m()); },
                     "½ ρ c_d A / m of the vehicle: 2.457e-4 for the built-in vehicle "
                     "(½ · 1.2 · 0.86 m² / 2100 kg)")
          .Doc("k_d, the drag coefficient of the particle model (3), also used for the lead vehicle in ACC",
               "(3); assumption: the paper gives no k_d, so the plant's drag is used; the paper's files set "
               "2.46e-4, that value rounded to three digits"));
  f.push_back(Boolean<S>("actuator_buffer", &S::controller, &SupervisorOptions::actuator_buffer)
                  .Default(false)
                  .Doc("`true`: ΔS_act = V τ_av. `false`: ΔS_act = 0. Gives S*_eff = S* − ΔS_act (30)",
                       "(30); 0 in §IX and §X-A (Tables I, II); V τ_av in §X-B (Table IV)"));
  f.push_back(
      Number<S>("full_braking_below_m", "m", NonNegative(), &S::controller,
                &SupervisorOptions::full_braking_below_m)
          .Default(10.0)
          .Doc("The controller switches to deterministic full braking u = −g m_lower when S*_eff falls "
               "below this value",
               "§VII-D-2: \"e.g. S*_eff < 10 m\""));
  f.push_back(
      Choices<S>("braking_model", NamesOf(controller::kBrakingModels), &S::controller,
                 &SupervisorOptions::braking_model)
          .Default(std::string(controller::ToString(kDefaultBrakingModel)))
          .DefaultNote("`\"full_stop\"` (the paper's files set `\"paper\"`)")
          .StructDefaultDiffers("SupervisorOptions keeps the paper's scheme for code that builds options "
                                "directly; files get the calibrated design (docs/calibration.md)")
          .Doc(
              "How the controller models and uses its braking capability (issue 11; see "
              "[calibration.md](calibration.md)). `\"paper\"`: the paper's literal scheme — stagewise "
              "\\|u_i\\| "
              "≤ g m_lower,i (40e), tail bound (32) from the work quantile, full braking u = −g m_lower(s). "
              "`\"abs\"`: the same plan, but full braking (S*_eff below `full_braking_below_m`, a failed or "
              "proven-infeasible solve) demands `abs_demand_mps2` so that ABS delivers the friction-limited "
              "braking a_v = −g μ̃ the work relation (17)-(18) assumes, and once ABS regulates during a "
              "required stop the controller latches full braking until V ≤ V_f. `\"pointwise_tail\"`: tail "
              "bound V_N² ≤ V_f² + 2 g ∫_tail m_lower. `\"pointwise_tail_abs\"`: both. `\"whole_stop\"`: one "
              "chance constraint on the whole stop from the ego (node bounds from work-quantile "
              "increments, tail from W_q(s, s+S*) − W_q(s, s+S)) with the ABS full braking. "
              "`\"abs_tight\"`: `\"abs\"`, and before an obstacle full braking also latches once the stop's "
              "chance constraint (25) over the remaining distance from the ego, ½(V² − V_f²) plus the "
              "friction work the brakes' lag (τ_av) loses, would exceed W_q(s, s+S*_eff) at the next "
              "control update. `\"abs_full\"`: `\"abs\"`, and a required stop before an obstacle is braked "
              "fully (ABS) from its first control update; the plan before it is the same. `\"full_stop\"`: "
              "the stop of "
              "`\"abs_full\"` and a plan made for it: before the stop every node's speed is capped at the "
              "largest from which that stop, noticed up to one control period late and with the lag's loss, "
              "meets the chance constraint (25) over S*_eff from the node",
              "§VII-C, §VII-D-2; `\"paper\"` reproduces Tables I, II and IV; the others are not in the paper "
              "(the paper mentions the ABS option in §VII-D-2 and does not pursue it)"));
  f.push_back(
      Choices<S>("prior_model", NamesOf(controller::kPriorModels), &S::controller,
                 &SupervisorOptions::prior_model)
          .DefaultOf(
              [](const S& s) { return Value(std::string(s.alternatives.empty() ? "stated" : "mixture")); },
              "`\"mixture\"` when the file has `[[friction.alternatives]]`, else `\"stated\"`")
          .ListedWhen([](const S& s) { return !s.alternatives.empty(); })
          .Doc(
              "Which friction the planner takes its quantiles from. `\"stated\"`: the stated class's GP "
              "(the paper, which assumes the classifier right). `\"mixture\"`: the mixture of the stated "
              "class and the `[[friction.alternatives]]` with their probabilities: the chance constraints "
              "take the mixture's work quantile, the stagewise bound (37) its pointwise quantile, m_lead its "
              "upper quantile or mean; with `[estimation] enabled` the class probabilities are updated by "
              "each class's marginal likelihood of the observations "
              "([misclassification.md](misclassification.md))",
              "§XI-f; not in the paper"));
  f.push_back(
      Number<S>("abs_demand_mps2", "m/s²", Positive(), &S::controller, &SupervisorOptions::abs_demand_mps2)
          .Default(12.0)
          .Doc("Deceleration demanded by full braking under the ABS models; above the road's friction limit "
               "the brakes saturate and ABS limits the deceleration to what the tyres transmit",
               "assumption: ≈ 1.2 g, above every envelope in the shipped files, as a production AEB "
               "requests full brake pressure"));
  f.push_back(
      Number<S>("control_rate_hz", "Hz", Closed(0.5, 1000.0), &S::sim, &SimOptions::control_rate_hz)
          .Default(20.0)
          .Doc("Rate of controller updates. The plant takes round(1 / (rate · `plant_step_s`)) steps per "
               "update, at least 1. The key lives in `[controller]` but is stored in the simulation options",
               "assumption: the paper gives no rate (its solves take 20–30 ms, §IX)"));
  t.rules = [](const S& s, const RuleContext& ctx) {
    const SupervisorOptions& o = s.controller;
    if (!(o.min_speed_mps < o.target_speed_mps)) {
      ctx.AtTable("controller.min_speed_kph", "V_min " + FormatNumber(o.min_speed_mps * 3.6) +
                                                  " km/h must be below target_speed_kph " +
                                                  FormatNumber(o.target_speed_mps * 3.6));
    }
    // controller.lag_s against the RK4 steps that integrate the lag mode of (3):
    // the MPC's spatial step over δs at speeds down to V_f (the speed it is asked to reach;
    // (6) at V: da/ds = −a/(τ_av V)) and, in ACC, the lead vehicle's step in time over
    // plant_step_s. Below controller::MinStableLagS one RK4 step amplifies the lag mode
    // instead of damping it, the prediction (or the lead) runs away from its command, and a
    // lead integrated that way overflows within milliseconds of braking (its position
    // grows without bound, then so does a tail integral over it, and the run hangs).
    const double lag = o.lag_s;
    const double ds = o.horizon_m / o.intervals;
    const double vf = o.target_speed_mps;
    const bool mpc = s.controller_kind == ControllerKind::kMpc;
    const bool acc = s.mode == Mode::kAcc;
    const double mpc_min = mpc ? controller::MinStableLagS(ds, vf) : 0.0;
    const double lead_min = acc ? controller::MinStableLagS(s.sim.plant_step_s) : 0.0;
    if (lag >= mpc_min && lag >= lead_min) return;
    std::string why;
    if (lag < mpc_min) {
      why = "one RK4 step over δs = " + G3(ds) +
            " m of the lag mode of (3)/(6) amplifies at speeds below δs/(2.785 τ_av) = " +
            G3(ds / (controller::kRk4StabilityLimit * lag)) + " m/s, above V_f = " + G3(vf) +
            " m/s, so the MPC's predictions run away from their command; the model needs lag_s >= δs/(2.785 "
            "V_f) = " +
            G3(mpc_min) + " s (or more intervals, or a higher target_speed_kph)";
    } else {
      why = "the lead vehicle integrates (3) with RK4 over plant_step_s = " + G3(s.sim.plant_step_s) +
            " s, which amplifies its lag mode below plant_step_s/2.785 = " + G3(lead_min) +
            " s (its state overflows once it brakes); decrease sim.plant_step_s or increase lag_s";
    }
    ctx.AtKey("controller.lag_s", "τ_av = " + FormatNumber(lag) + " s is too small: " + why +
                                      " (when lag_s is not given it is vehicle.actuator_time_constant_s)");
  };
  return t;
}

TableSchema AebTable() {
  TableSchema t{"aeb", false, {}, {}, {}, {}};
  const std::string pos_note = "(±1000 km; assumption: beyond, runs hang in the GP integrals)";
  t.fields.push_back(
      Number<S>("braking_start_m", "m", Position(), &S::aeb, &AebOptions::braking_start_m)
          .Default(50.0)
          .RangeNote(pos_note + ", and `< stop_at_m`")
          .Doc("Position where the obstacle requirement starts, i.e. where braking begins. The "
               "pre-braking speed is measured here",
               "§IX: \"Braking begins at 50 m\""));
  t.fields.push_back(Number<S>("stop_at_m", "m", Position(), &S::aeb, &AebOptions::stop_at_m)
                         .Default(80.0)
                         .RangeNote(pos_note + ", and `> braking_start_m`")
                         .Doc("s_obs, the position by which V_f must be reached",
                              "(27); §IX: V_f at 80 m, i.e. 30 m ahead"));
  t.fields.push_back(Number<S>("cruise_stopping_distance_m", "m", Positive(), &S::aeb,
                               &AebOptions::cruise_stopping_distance_m)
                         .Default(30.0)
                         .Doc("S* during the cruise phase, before `braking_start_m`", "§IX: S* = 30 m"));
  t.rules = [](const S& s, const RuleContext& ctx) {
    if (!(s.aeb.stop_at_m > s.aeb.braking_start_m)) {
      ctx.AtTable("aeb.stop_at_m", "stop_at_m " + FormatNumber(s.aeb.stop_at_m) +
                                       " must be greater than braking_start_m " +
                                       FormatNumber(s.aeb.braking_start_m));
    }
    // An AEB run starts in its cruise phase: the pre-braking speed is measured at
    // braking_start_m, and a start at or past it (or past the stop point) is no AEB run.
    if (s.mode == Mode::kAeb && !(s.initial_position_m < s.aeb.braking_start_m)) {
      ctx.AtKey("scenario.initial_position_m", "initial_position_m " + FormatNumber(s.initial_position_m) +
                                                   " must be less than aeb.braking_start_m " +
                                                   FormatNumber(s.aeb.braking_start_m) +
                                                   " (an AEB run starts before braking begins)");
    }
  };
  return t;
}

TableSchema AccTable() {
  TableSchema t{"acc", false, {}, {}, {}, {}};
  auto& f = t.fields;
  // Assumption: a lead within 10 km (far beyond sensing); the tail integrals grow with the
  // gap, so a far larger gap makes each run slow.
  f.push_back(
      Number<S>("initial_gap_m", "m", OpenClosed(0.0, 1e4), &S::acc, &AccOptions::initial_gap_m)
          .Default(50.0)
          .RangeNote("(assumption: 10 km, far beyond sensing; the tail integrals grow with the gap)")
          .Doc("Initial ego–lead distance. The lead starts at `initial_position_m` + gap", "§X: 50 m"));
  f.push_back(Number<S>("lead_speed_kph", "km/h", Open(0.0, 400.0), &S::acc, &AccOptions::lead_speed_mps)
                  .Scale(kKph)
                  .Default(60.0)
                  .Doc("V_lead, the lead's initial (cruise) speed", "§X: 60 km/h"));
  f.push_back(Number<S>("lead_brake_at_m", "m", Position(), &S::acc, &AccOptions::lead_brake_at_m)
                  .Default(175.0)
                  .RangeNote("(±1000 km; assumption: beyond, runs hang in the GP integrals)")
                  .Doc("Position at which the lead starts to brake", "§X: \"begins braking at 175 m\""));
  f.push_back(
      Choices<S>("lead_friction",
                 {{"upper", static_cast<int>(controller::LeadFriction::kUpper)},
                  {"mean", static_cast<int>(controller::LeadFriction::kMean)},
                  {"shared_road", static_cast<int>(controller::LeadFriction::kSharedRoad)}},
                 &S::controller, &SupervisorOptions::lead_friction)
          .DefaultOf(
              [](const S& s) {
                return Value(std::string(s.mode == Mode::kAcc &&
                                                 controller::BrakesAtFrictionLimit(s.controller.braking_model)
                                             ? "shared_road"
                                             : "upper"));
              },
              "`\"shared_road\"` in ACC when `controller.braking_model` brakes at the friction limit (every "
              "model but `\"paper\"` and `\"pointwise_tail\"`, so with the file default `\"full_stop\"`), "
              "else `\"upper\"` (AEB: unused); the paper's files set `\"upper\"` or `\"mean\"`")
          .Doc("m_lead in (28). `\"upper\"`: the GP upper bound (38), i.e. the lead's worst-case (shortest) "
               "stop. `\"mean\"`: the posterior mean. `\"shared_road\"`: the lead brakes at the friction "
               "limit of the same road, its braking friction cancels and the tail bound (32) becomes the "
               "chance constraint on the friction under the gap, V_S² <= V_L² + 2 (m_F − z σ_F) with "
               "F = W(s + S, s_lead) − W(x̂_lead − Δd_min, x̂_lead) (docs/acc_shared_road.md)",
               "(28), (38), §X-A; a factor of Table II; `shared_road` is not in the paper"));
  f.push_back(
      Boolean<S>("occlusion", &S::controller, &SupervisorOptions::occlusion)
          .Default(false)
          .Doc("`true`: friction is known only up to the lead. Beyond it the prior mean and the planning "
               "amplitude are held at their values at the lead, m(s_lead) and a(s_lead), while the Matérn "
               "correlation k0(\\|s − s′\\|) is kept, so the held road is as variable as any other stretch "
               "(not one fully correlated value); observations beyond the lead are not used",
               "§X-A, and (28): \"a constant bound m_lead(s_lead)\"; a factor of Table II; `true` in Table "
               "IV"));
  f.push_back(
      Number<S>("standstill_gap_m", "m", NonNegative(), &S::controller, &SupervisorOptions::standstill_gap_m)
          .DefaultOf([](const S& s) { return Value(s.mode == Mode::kAcc ? 2.0 : 0.0); },
                     "2.0 if `mode = \"acc\"`, 0.0 if `mode = \"aeb\"`")
          .Doc("Δd_min, the standstill gap in (27), (29) and (41). In ACC it is also the hit threshold",
               "(27), (29), (41); assumption: the paper gives no value, and 2 m is a common standstill gap"));
  t.rules = [](const S& s, const RuleContext& ctx) {
    // (S1) assumes the ego brakes at the friction limit when it must; full braking at
    // −g m_lower (the paper's scheme) breaks the premise and hits in nearly every run.
    if (s.mode == Mode::kAcc && s.controller.lead_friction == controller::LeadFriction::kSharedRoad &&
        !controller::BrakesAtFrictionLimit(s.controller.braking_model)) {
      ctx.AtKey(
          "acc.lead_friction",
          "lead_friction \"shared_road\" needs a controller.braking_model that brakes at the friction limit "
          "(abs, pointwise_tail_abs, whole_stop, abs_tight, abs_full, full_stop), not \"" +
              std::string(controller::ToString(s.controller.braking_model)) +
              "\"; use lead_friction = \"upper\" with it (docs/acc_shared_road.md)");
    }
  };
  return t;
}

TableSchema RssTable() {
  using controller::RssReading;
  TableSchema t{"rss", false, {}, {}, {}, {}};
  t.fields.push_back(Number<S>("k1", "1/s²", NonNegative(), &S::rss, &RssOptions::k1)
                         .Default(15.0)
                         .Doc("Proportional gain on e_Δs", "(44), §X-B: [k1, k2] = [15, 0.2]"));
  t.fields.push_back(Number<S>("k2", "1/s", NonNegative(), &S::rss, &RssOptions::k2)
                         .Default(0.2)
                         .Doc("Derivative gain on ė_Δs", "(44), §X-B"));
  t.fields.push_back(Choices<S>("clip",
                                {{"lower_bound", static_cast<int>(controller::RssClip::kMeanLowerBound)},
                                 {"ego_lower_bound", static_cast<int>(controller::RssClip::kLowerBoundAtEgo)},
                                 {"none", static_cast<int>(controller::RssClip::kNone)}},
                                &S::rss, &RssOptions::reading, &RssReading::clip)
                         .Default(std::string("lower_bound"))
                         .Doc("The clip of (44). `\"lower_bound\"`: at −m̄_lower g, as (44) is written; "
                              "`\"ego_lower_bound\"`: at "
                              "−m_lower(s) g, the lower bound where the ego is; `\"none\"`: unclipped, "
                              "braking limited only by the "
                              "tyres/ABS",
                              "(44); the reading used for Table IV and why: `table4_acc_baseline.toml`, "
                              "[rss_baseline.md](rss_baseline.md)"));
  t.fields.push_back(
      Choices<S>("window",
                 {{"to_lead", static_cast<int>(controller::RssWindow::kToLead)},
                  {"to_stop", static_cast<int>(controller::RssWindow::kToStop)}},
                 &S::rss, &RssOptions::reading, &RssReading::window)
          .Default(std::string("to_lead"))
          .Doc("The interval over which m̄_lower of (41) and (44) averages (37). `\"to_lead\"`: "
               "[s, s_lead], as §VIII writes; `\"to_stop\"`: the ego's stopping stretch [s, s_lead + "
               "V_lead²/(2 g m_lead) − Δd_min] of (29), which (41) is said to reduce",
               "(41), §VIII; `table4_rss_readings.toml` runs every clip × window"));
  return t;
}

TableSchema SimTable() {
  TableSchema t{"sim", false, {}, {}, {}, {}};
  auto& f = t.fields;
  f.push_back(
      Number<S>("plant_step_s", "s", OpenClosed(0.0, 0.001), &S::sim, &SimOptions::plant_step_s)
          .Default(0.001)
          .Doc("Integration step of the vehicle plant",
               "assumption: a 1 ms step for the plant's wheel and actuator dynamics (the paper gives none)"));
  f.push_back(
      Number<S>("log_step_s", "s", Closed(0.0, 10.0), &S::sim, &SimOptions::log_step_s)
          .RangeOf([](const S& s) { return Closed(s.sim.plant_step_s, 10.0); })
          .Default(0.01)
          .Doc("Decimation of the logged trajectory: one sample every round(`log_step_s` / `plant_step_s`) "
               "plant steps",
               "assumption: 100 Hz is enough for plots and jerk metrics"));
  f.back().range_text = "[`plant_step_s`, 10]";  // range_of above checks it
  f.push_back(
      Number<S>("max_time_s", "s", OpenClosed(0.0, 3600.0), &S::sim, &SimOptions::max_time_s)
          .Default(60.0)
          .RangeNote(", and max_time_s / plant_step_s <= 1e7 plant steps (budget, ~10 s of CPU per run)")
          .Doc("Upper bound on the simulated time of one run",
               "assumption (the shipped files use 30 s for AEB and 40 s for ACC)"));
  f.push_back(
      Number<S>("friction_grid_step_m", "m", Closed(1e-3, 100.0), &S::sim, &SimOptions::friction_grid_step_m)
          .Default(0.25)
          .RangeNote(", and (road_length_m + 10) / friction_grid_step_m <= 1e7 grid points")
          .Doc("Spacing of the grid on which the true friction is sampled. Values between nodes are "
               "interpolated linearly",
               "assumption: fine compared with ℓ = 15 m"));
  f.push_back(
      Number<S>("road_length_m", "m", OpenClosed(0.0, 1e6), &S::sim, &SimOptions::road_length_m)
          .Default(400.0)
          .RangeNote(", and the grid-point budget of friction_grid_step_m")
          .Doc(
              "The truth is sampled on [`initial_position_m` − 10 m, `initial_position_m` + `road_length_m`] "
              "and held constant outside",
              "assumption: it covers the §X manoeuvre (the lead brakes at 175 m)"));
  t.rules = [](const S& s, const RuleContext& ctx) {
    // Budgets (assumptions): a run is at most 1e7 plant steps and the true friction at most
    // 1e7 grid points (80 MB); beyond, exit 2 instead of a hang or an allocation failure.
    if (const double steps = s.sim.max_time_s / s.sim.plant_step_s; !(steps <= 1e7)) {
      ctx.AtTable("sim.max_time_s", "max_time_s / plant_step_s = " + FormatNumber(steps) +
                                        " plant steps exceeds the budget of 1e7");
    }
    if (const double points = (s.sim.road_length_m + 10.0) / s.sim.friction_grid_step_m; !(points <= 1e7)) {
      ctx.AtTable("sim.road_length_m",
                  "(road_length_m + 10) / friction_grid_step_m = " + FormatNumber(points) +
                      " friction grid points exceeds the budget of 1e7");
    }
  };
  return t;
}

// [road]: friction envelopes and road length from an OpenDRIVE file.
TableSchema RoadTable() {
  TableSchema t{"road", false, {}, {}, {}, {}};
  auto& f = t.fields;
  const RoadOptions d;
  f.push_back(
      String<S>("opendrive", &S::road, &RoadOptions::opendrive)
          .Default(std::string())
          .DefaultNote("none: the road of `[friction]` and `sim.road_length_m`")
          .RangeNote("a path relative to the file that writes it (an ASAM OpenDRIVE 1.4–1.8 `.xodr` file)")
          .Doc(
              "The OpenDRIVE file the road comes from: the friction envelopes along the driven lane from its "
              "`<material>` records, and `sim.road_length_m` from the roads' `length` (less "
              "`scenario.initial_position_m`)",
              "issue 28 §1; the paper's envelopes are a camera's (§V-A)"));
  f.push_back(String<S>("road_id", &S::road, &RoadOptions::road_id)
                  .Default(std::string())
                  .DefaultNote("required with `opendrive`")
                  .Doc("The `<road id>` of the first road driven", "issue 28 §1"));
  f.push_back(
      Integer<S>("lane_id", -1000, 1000, &S::road, &RoadOptions::lane_id)
          .Default(static_cast<long long>(d.lane_id))
          .Doc("The `<lane id>` driven, as OpenDRIVE numbers them (negative: right of the reference line). "
               "fasp drives it along the road's +s",
               "issue 28 §1"));
  f.push_back(
      Integer<S>("follow_successors", 0, 1000, &S::road, &RoadOptions::follow_successors)
          .Default(static_cast<long long>(d.follow_successors))
          .Doc("How many roads after the first to drive, each the `<link><successor elementType=\"road\" "
               "contactPoint=\"start\">` of the one before (the lane continues as its own `<link><successor "
               "id>`, else with the same id). A junction, a successor entered at its end or a loop before "
               "that "
               "many roads is an error",
               "issue 28 §1"));
  f.push_back(
      Choices<S>("mapping", {{"friction", 0}, {"surface", 1}}, &S::road, &RoadOptions::by_surface)
          .Default(std::string("friction"))
          .Doc("How a `<material>` record becomes an envelope. `\"friction\"`: its `friction` as the centre, "
               "± `friction_half_width`. `\"surface\"`: its `surface` code through the class table "
               "`surface_classes`",
               "issue 28 §1"));
  f.push_back(
      Number<S>("friction_half_width", "–", Open(0.0, 5.0), &S::road, &RoadOptions::friction_half_width)
          .Default(d.friction_half_width)
          .Doc("Half the envelope's width around a material's `friction` (`mapping = \"friction\"`)",
               "assumption: ±0.1, the half-width of the paper's snow and ice envelopes (§X: 0.4 ± 0.1, 0.2 ± "
               "0.1)"));
  f.push_back(
      String<S>("surface_classes", &S::road, &RoadOptions::surface_classes)
          .Default(std::string())
          .DefaultNote("the shipped `assets/roads/surface_classes.toml`")
          .RangeNote(
              "a path relative to the file that writes it: a TOML file with one table per surface code, "
              "each with `lower` and `upper` (and an optional `description`)")
          .Doc("The class table of `mapping = \"surface\"`: surface code → envelope", "issue 28 §1"));
  f.push_back(
      Number<S>("transition_width_m", "m", NonNegative(), &S::road, &RoadOptions::transition_width_m)
          .Default(d.transition_width_m)
          .Doc("Sigmoid scale (`width_m` of `[[friction.transitions]]`) of each change between material "
               "records, centred where the new record starts",
               "assumption: 1 m, a surface change over a few metres (the §X files use 5 m for a camera's "
               "fit)"));
  t.listed = [](const S& s) { return !s.road.opendrive.empty(); };
  return t;
}

TableSchema MonteCarloTable() {
  TableSchema t{"monte_carlo", false, {}, {}, {}, {}};
  t.fields.push_back(Integer<S>("runs", 1, 100000000, &S::monte_carlo, &MonteCarloOptions::runs)
                         .Default(1000LL)
                         .Doc("Runs per scenario (per combination of a sweep). `fasp mc --runs` overrides it",
                              "§IX, §X: 1,000 runs"));
  t.fields.push_back(
      Integer<S>("seed", 0, 2147483647, &S::monte_carlo, &MonteCarloOptions::seed)
          .Default(1LL)
          .Doc("Base seed. Run k uses `MixSeed(seed, k)` (`sim/run/seeding.h`), so results do not depend "
               "on the number of threads. `fasp mc --seed` overrides it",
               "assumption: any fixed seed; runs are deterministic"));
  return t;
}

// [vehicle]: every parameter of the evaluation plant (sim/plant/vehicle_plant.h, where each
// built-in value is sourced or marked as an assumption). Ranges are plausibility bounds for
// road vehicles (assumption): they keep a mistyped value from producing a plant that
// diverges or a run that never ends.
TableSchema VehicleTable() {
  TableSchema t{"vehicle", false, {}, {}, {}, {}};
  auto& f = t.fields;
  const VehicleParams d;
  auto num = [&](std::string key, std::string unit, Range range, double VehicleParams::*m,
                 std::string meaning, std::string paper) {
    f.push_back(Number<S>(std::move(key), std::move(unit), range, &S::vehicle, m)
                    .Default(d.*m)
                    .Doc(std::move(meaning), std::move(paper)));
  };
  num("mass_kg", "kg", Closed(100.0, 60000.0), &VehicleParams::mass_kg, "m, total vehicle mass incl. wheels",
      "built-in: assumption, 2,100 kg, the paper's vehicle class (XC40 Recharge twin: 2,150–2,250 kg)");
  num("wheelbase_m", "m", Closed(0.5, 20.0), &VehicleParams::wheelbase_m, "L, wheelbase",
      "built-in: Volvo XC40/EX40 manufacturer data, 2,702 mm");
  num("cog_to_front_axle_m", "m", Open(0.0, 20.0), &VehicleParams::cog_to_front_axle_m,
      "l_f, CoG to front axle (l_r = L − l_f); sets the static axle loads",
      "built-in: assumption, 51 % static front load");
  f.back().range_of = [](const S& s) { return Open(0.0, s.vehicle.wheelbase_m); };
  f.back().range_note = ", and `< wheelbase_m`";
  num("cog_height_m", "m", OpenClosed(0.0, 5.0), &VehicleParams::cog_height_m,
      "h, CoG height above ground; sets the dynamic load transfer m a h / L",
      "built-in: assumption, 0.60 m, a compact SUV lowered by a floor battery");
  num("pitch_inertia_kg_m2", "kg m²", Closed(1.0, 1e7), &VehicleParams::pitch_inertia_kg_m2,
      "I_y, pitch moment of inertia of the body", "built-in: assumption, m k² with k ≈ 0.48 L");
  num("spring_rate_front_N_per_m", "N/m", OpenClosed(0.0, 1e7), &VehicleParams::spring_rate_front_N_per_m,
      "Suspension wheel rate per front corner; with the rear rate it gives the pitch stiffness "
      "2 (k_f l_f² + k_r l_r²)",
      "built-in: assumption, 32 kN/m (1.3 Hz pitch frequency)");
  num("spring_rate_rear_N_per_m", "N/m", OpenClosed(0.0, 1e7), &VehicleParams::spring_rate_rear_N_per_m,
      "Suspension wheel rate per rear corner", "built-in: assumption, as front");
  num("damping_rate_front_N_s_per_m", "N s/m", Closed(0.0, 1e6), &VehicleParams::damping_rate_front_N_s_per_m,
      "Damping rate per front corner; with the rear rate it gives the pitch damping 2 (c_f l_f² + c_r l_r²)",
      "built-in: assumption, pitch damping ratio ≈ 0.4");
  num("damping_rate_rear_N_s_per_m", "N s/m", Closed(0.0, 1e6), &VehicleParams::damping_rate_rear_N_s_per_m,
      "Damping rate per rear corner", "built-in: assumption, as front");
  num("air_density_kg_per_m3", "kg/m³", Closed(0.5, 2.0), &VehicleParams::air_density_kg_per_m3,
      "ρ, air density (aerodynamic drag ½ ρ c_d A V²)", "built-in: assumption, ISA sea level at ≈ 20 °C");
  num("drag_area_m2", "m²", Closed(0.0, 20.0), &VehicleParams::drag_area_m2,
      "c_d A, drag area. With ρ and m it gives the default k_d = ½ ρ c_d A / m of `controller.drag_per_m`",
      "built-in: assumption, c_d ≈ 0.33 × A ≈ 2.6 m²");
  num("wheel_radius_m", "m", Closed(0.1, 2.0), &VehicleParams::wheel_radius_m, "r, effective rolling radius",
      "built-in: assumption, 235/50 R19 (≈ 0.97 of 0.359 m)");
  num("wheel_inertia_kg_m2", "kg m²", OpenClosed(0.0, 100.0), &VehicleParams::wheel_inertia_kg_m2,
      "J_w, spin inertia of one wheel (rim, tyre, disc, hub, half-shaft)",
      "built-in: assumption, typical for 19\" wheels with brake discs");
  num("tire_B", "–", OpenClosed(0.0, 100.0), &VehicleParams::tire_B, "B, Magic Formula stiffness factor",
      "built-in: the \"dry tarmac\" set (B, C, D, E) = (10, 1.9, 1, 0.97) after Pacejka");
  num("tire_C", "–", OpenClosed(1.0, 2.0), &VehicleParams::tire_C,
      "C, Magic Formula shape factor (a single peak)", "built-in: as tire_B");
  num("tire_D", "–", OpenClosed(0.0, 10.0), &VehicleParams::tire_D,
      "D, Magic Formula peak factor relative to μ F_z (1: the peak force is μ(s) F_z)",
      "built-in: as tire_B");
  num("tire_E", "–", Closed(-10.0, 1.0), &VehicleParams::tire_E, "E, Magic Formula curvature factor",
      "built-in: as tire_B");
  num("slip_regularisation_speed_mps", "m/s", OpenClosed(0.0, 10.0),
      &VehicleParams::slip_regularisation_speed_mps, "v_ε in κ = (rω − V)/sqrt(V² + v_ε²)",
      "built-in: assumption, 0.3 m/s");
  num("actuator_time_constant_s", "s", OpenClosed(0.0, 10.0), &VehicleParams::actuator_time_constant_s,
      "Brake (and drive) torque actuator time constant. It is also the default τ_av of `controller.lag_s`",
      "built-in: assumption, 0.15 s, the middle of the 0.1–0.2 s of brake-by-wire chains");
  num("front_brake_share", "–", Closed(0.0, 1.0), &VehicleParams::front_brake_share,
      "Share of the brake torque on the front axle when `electronic_brake_distribution = false`",
      "built-in: assumption, 0.65, a common fixed front bias");
  f.push_back(
      Boolean<S>("electronic_brake_distribution", &S::vehicle, &VehicleParams::electronic_brake_distribution)
          .Default(d.electronic_brake_distribution)
          .Doc("EBD on/off. `true`: brake torque split in proportion to the current axle loads; `false`: the "
               "fixed `front_brake_share`",
               "built-in: assumption, EBD is standard on current cars"));
  num("max_brake_torque_front_N_m", "N m", OpenClosed(0.0, 1e6), &VehicleParams::max_brake_torque_front_N_m,
      "Maximum brake torque of the front axle (two wheels)",
      "built-in: assumption, locks the wheels on μ = 1.2");
  num("max_brake_torque_rear_N_m", "N m", OpenClosed(0.0, 1e6), &VehicleParams::max_brake_torque_rear_N_m,
      "Maximum brake torque of the rear axle (two wheels)", "built-in: assumption");
  num("max_drive_torque_N_m", "N m", Closed(0.0, 1e6), &VehicleParams::max_drive_torque_N_m,
      "Maximum drive torque at the rear axle (rear-wheel drive)",
      "built-in: assumption, 420 N m motor × ≈ 10 reduction");
  num("pi_proportional_gain", "–", Closed(0.0, 100.0), &VehicleParams::pi_proportional_gain,
      "K_p of the PI on the acceleration error", "built-in: assumption");
  num("pi_integral_gain_per_s", "1/s", Closed(0.0, 1000.0), &VehicleParams::pi_integral_gain_per_s,
      "K_i of the PI on the acceleration error", "built-in: assumption (loop damping ≈ 1.1)");
  num("pi_integral_limit_mps2", "m/s²", Closed(0.0, 100.0), &VehicleParams::pi_integral_limit_mps2,
      "Clamp of the PI integral state", "built-in: assumption");
  num("abs_target_slip", "–", Open(0.0, 1.0), &VehicleParams::abs_target_slip,
      "κ*, the slip ABS (braking) and TCS (drive) regulate to when they limit torque",
      "built-in: assumption, 0.15, just below the Magic Formula peak (≈ 0.18)");
  num("abs_slip_time_constant_s", "s", OpenClosed(0.0005, 10.0), &VehicleParams::abs_slip_time_constant_s,
      "τ_κ, time constant with which the limiter pulls the slip to κ*",
      "built-in: assumption, 20 ms (ABS modulators act within 10–30 ms); above half the largest plant step");
  num("abs_min_speed_mps", "m/s", Closed(0.0, 10.0), &VehicleParams::abs_min_speed_mps,
      "Below this speed the ABS is off and the wheels may lock", "built-in: assumption, 1 m/s");
  num("standstill_speed_mps", "m/s", Closed(0.0, 10.0), &VehicleParams::standstill_speed_mps,
      "Below this speed the PI integral is frozen (standstill)", "built-in: assumption");
  return t;
}

// [estimation] (the paper leaves closed-loop estimation open, §XI-h). Every value
// is an assumption (the paper has no estimator); sim/plant/friction_estimator.h gives the reasons.
TableSchema EstimationTable() {
  TableSchema t{"estimation", false, {}, {}, {}, {}};
  auto& f = t.fields;
  using E = EstimationOptions;
  const E d;
  f.push_back(
      Boolean<S>("enabled", &S::estimation, &E::enabled)
          .Default(d.enabled)
          .Doc("Own-vehicle friction observations condition the planning posterior (16) at every control "
               "update. `false`: the paper's planner",
               "§XI-h (future work in the paper); issue 17"));
  auto num = [&](std::string key, std::string unit, Range range, double E::*m, std::string meaning,
                 std::string paper) {
    f.push_back(Number<S>(std::move(key), std::move(unit), range, &S::estimation, m)
                    .Default(d.*m)
                    .Doc(std::move(meaning), std::move(paper)));
  };
  num("wheel_speed_noise_radps", "rad/s", Closed(0.0, 100.0), &E::wheel_speed_noise_radps,
      "White noise on each 1 ms wheel-speed sample",
      "assumption: 0.02 rad/s, a 48-tooth sensor with edge timing");
  num("accel_noise_mps2", "m/s²", Closed(0.0, 100.0), &E::accel_noise_mps2,
      "White noise on each 1 ms longitudinal-acceleration sample",
      "assumption: 0.05 m/s², automotive MEMS at 1 kHz");
  num("radius_mismatch_std", "–", Closed(0.0, 0.1), &E::radius_mismatch_std,
      "Per-run relative rear/front rolling-radius mismatch (tyre wear, pressure); the slip-slope fit "
      "estimates it",
      "assumption: 1e-3 after the ESC's radius adaptation");
  f.push_back(Boolean<S>("abs_observations", &S::estimation, &E::abs_observations)
                  .Default(d.abs_observations)
                  .Doc("ABS observations (utilised friction while both axles are ABS-limited) on/off",
                       "issue 17 §1"));
  num("abs_bin_m", "m", Closed(0.01, 1000.0), &E::abs_bin_m, "Travel per ABS observation",
      "assumption: 1 m (Fig. 2 averages over 5 m; ℓ = 15 m loses little at 1 m)");
  num("abs_settle_s", "s", Closed(0.0, 10.0), &E::abs_settle_s,
      "ABS must have been active on both axles this long before samples count",
      "assumption: 0.1 s, five slip time constants");
  num("abs_model_floor_std", "–", OpenClosed(0.0, 10.0), &E::abs_model_floor_std,
      "Model floor of an ABS observation's noise standard deviation",
      "assumption: 0.01; tests/sim/friction_estimator_test.cpp checks the z-scores over μ in [0.2, 1.2]");
  f.push_back(
      Boolean<S>("slip_slope_observations", &S::estimation, &E::slip_slope_observations)
          .Default(d.slip_slope_observations)
          .Doc("Slip-slope observations (normal driving: slip regressed on the measured tyre force) on/off",
               "issue 17 §1"));
  num("slip_window_m", "m", Closed(0.1, 1000.0), &E::slip_window_m, "Travel per slip-slope regression window",
      "assumption: 5 m");
  num("slip_block_s", "s", Closed(0.001, 10.0), &E::slip_block_s, "Block averaging before the regression",
      "assumption: 0.05 s");
  num("slip_min_force_spread", "–", Closed(0.0, 10.0), &E::slip_min_force_spread,
      "Excitation gate: a window whose standard deviation of f = F_r / F_zr across blocks is smaller is "
      "dropped",
      "assumption: 0.01 (with less, the window says little and the linearised noise is unreliable)");
  num("slip_max_std", "–", OpenClosed(0.0, 10.0), &E::slip_max_std,
      "A window whose standard error of 1/μ times μ̂² exceeds this is dropped",
      "assumption: 0.25 (less informative than the damp prior's own ±0.1 amplitude is hardly worth it)");
  num("slip_max_slip", "–", Open(0.0, 1.0), &E::slip_max_slip,
      "Samples whose measured rear slip exceeds this are not used for slip slope (near the tyre curve's peak "
      "the "
      "slip says little about μ and a block beyond the curve's reach bounds the fit from below)",
      "assumption: 0.09, half the nominal peak slip (the first window after a TCS event was biased +0.007)");
  num("slip_model_floor_std", "–", OpenClosed(0.0, 10.0), &E::slip_model_floor_std,
      "Model floor of a slip-slope observation's noise standard deviation",
      "assumption: 0.01 (0.03 dominated every window and mis-weighted them); "
      "tests/sim/friction_estimator_test.cpp checks the z-scores");
  num("report_drift_per_sqrt_s", "1/√s", Closed(0.0, 10.0), &E::report_drift_per_sqrt_s,
      "Fleet reports: noise grows with age as sqrt(noise_std² + drift² · age)",
      "assumption: 0.002 1/√s, an extra ±0.05 after 10 minutes");
  f.push_back(
      Number<S>("freeze_margin_m", "m", Closed(0.0, 1000.0), &S::estimation, &E::freeze_margin_m)
          .Default(d.freeze_margin_m)
          .Doc("Own observations (and reports) this far behind the ego enter the Kalman filter along s "
               "(O(1) each); nearer ones condition each update explicitly",
               "assumption: 10 m, more than an observation's position lags its arrival (window 5 m)"));
  t.listed = [](const S& s) { return !(s.estimation == EstimationOptions{}); };
  return t;
}

// [truth]: a prior that is wrong on purpose.
TableSchema TruthTable() {
  TableSchema t{"truth", false, {}, {}, {}, {}};
  auto& f = t.fields;
  using gp::FrictionEnvelope;
  f.push_back(
      Number<S>("lower", "–", Open(0.0, 10.0), &S::truth_envelope, &FrictionEnvelope::lower)
          .DefaultOf([](const S& s) { return Value(s.friction.envelope.lower); }, "`friction.lower`")
          .RangeNote(", and `lower <= upper`")
          .Doc("Lower envelope of the road the Monte Carlo truth is sampled from, at the road start (the "
               "prior's transitions, confidence level, length scale and uniformity are kept). Differing "
               "from `friction.lower`: the prior is wrong on purpose",
               "issue 17 §4; the paper's truth is sampled from the prior"));
  f.push_back(Number<S>("upper", "–", Open(0.0, 10.0), &S::truth_envelope, &FrictionEnvelope::upper)
                  .DefaultOf([](const S& s) { return Value(s.friction.envelope.upper); }, "`friction.upper`")
                  .Doc("Upper envelope of the true road", "issue 17 §4"));
  // The envelope keys are listed only where they differ from the prior, so that summaries
  // of measured roads do not show an envelope that is not used.
  f[0].listed = f[1].listed = [](const S& s) { return s.TruthDiffersFromPrior(); };
  f.push_back(
      String<S>("profile_csv", &S::truth_profile_csv)
          .Default(std::string())
          .DefaultNote("none: the truth is sampled")
          .RangeNote("a path relative to the file that writes it; a header line `s_m,mu`, one point per line "
                     "(`s_m` strictly increasing, `mu` in [0, 10)), `#` comments; the points must cover "
                     "[`initial_position_m`, `initial_position_m` + `sim.road_length_m`]")
          .ListedWhen([](const S& s) { return !s.truth_profile_csv.empty(); })
          .Doc("A measured friction profile μ(s) that every run drives instead of a sampled road; the Monte "
               "Carlo goes over the other random inputs (sensors, simulated reports). The points are joined "
               "linearly and read on the grid of `sim.friction_grid_step_m` (held constant before the first "
               "and after the last point)",
               "the paper's truth is sampled from the prior (§IX, §X); Fig. 2 shows a measured profile; "
               "issue 28 §2"));
  f.push_back(
      String<S>("profiles_dir", &S::truth_profiles_dir)
          .Default(std::string())
          .DefaultNote("none")
          .RangeNote("a folder relative to the file that writes it, holding at least one `*.csv` file of "
                     "the `profile_csv` form")
          .ListedWhen([](const S& s) { return !s.truth_profiles_dir.empty(); })
          .Doc("A library of measured profiles: its `*.csv` files in sorted name order (bytewise), run k "
               "driving file k mod n. Other files and sub-folders are not read",
               "issue 28 §2"));
  t.rules = [](const S& s, const RuleContext& ctx) {
    if (s.truth_envelope.lower > s.truth_envelope.upper) {
      ctx.AtKey("truth.lower", "lower " + FormatNumber(s.truth_envelope.lower) + " must be <= upper " +
                                   FormatNumber(s.truth_envelope.upper));
    }
    const bool csv = !s.truth_profile_csv.empty(), dir = !s.truth_profiles_dir.empty();
    if (csv && dir) ctx.AtKey("truth.profiles_dir", "give truth.profile_csv or truth.profiles_dir, not both");
    if ((csv || dir) && s.TruthDiffersFromPrior()) {
      ctx.AtKey(s.truth_envelope.lower != s.friction.envelope.lower ? "truth.lower" : "truth.upper",
                "an envelope of the truth has no use with a measured truth (truth.profile_csv or "
                "truth.profiles_dir)");
    }
  };
  t.listed = [](const S& s) {
    return s.TruthDiffersFromPrior() || !s.truth_profile_csv.empty() || !s.truth_profiles_dir.empty();
  };
  return t;
}

std::vector<TableSchema> MakeTables() {
  return {ScenarioTable(),   FrictionTable(), CameraTable(), ControllerTable(), AebTable(),
          AccTable(),        RssTable(),      SimTable(),    MonteCarloTable(), VehicleTable(),
          EstimationTable(), TruthTable(),    RoadTable()};
}

std::vector<Field<FrictionReport>> MakeReports() {
  using R = FrictionReport;
  std::vector<Field<R>> f;
  f.push_back(Number<R>("at_m", "m", Position(), &R::at_m)
                  .Doc("Position of the reported friction", "(16), §V-B-a (\"cloud data\")"));
  f.push_back(
      Number<R>("mu", "–", Open(0.0, 10.0), &R::mu)
          .DefaultOf([](const R&) { return Value(std::numeric_limits<double>::quiet_NaN()); },
                     "none: simulated from the run's truth")
          .Doc("Reported friction; omitted: truth(`at_m`) plus noise of the report's standard deviation at "
               "t = 0 (own random stream, so the truth stays the one sampled road)",
               "(16)"));
  f.push_back(Number<R>("noise_std", "–", OpenClosed(0.0, 10.0), &R::noise_std)
                  .Doc("Noise standard deviation when it was measured", "assumption of each file"));
  f.push_back(Number<R>("age_s", "s", Closed(0.0, 1e9), &R::age_s)
                  .Default(0.0)
                  .Doc("Age of the report when the run starts; the noise at run time t is sqrt(noise_std² + "
                       "`estimation.report_drift_per_sqrt_s`² (age_s + t))",
                       "assumption of each file"));
  return f;
}

std::vector<Field<FrictionAlternative>> MakeAlternatives() {
  using A = FrictionAlternative;
  std::vector<Field<A>> f;
  f.push_back(Number<A>("lower", "–", Open(0.0, 10.0), &A::lower)
                  .RangeNote(", and `lower <= upper`")
                  .Doc("μ_envL of the class, over the whole road (an alternative has no transitions)",
                       "§XI-f; ice 0.1 (the §X files' 0.2 ± 0.1)"));
  f.push_back(
      Number<A>("upper", "–", Open(0.0, 10.0), &A::upper).Doc("μ_envU of the class", "§XI-f; ice 0.3"));
  f.push_back(
      Number<A>("probability", "–", Closed(0.0, 1.0), &A::probability)
          .RangeNote("; the alternatives' probabilities sum to at most 1")
          .Doc("P(true class = this one | the stated label): a row of the classifier's confusion matrix. "
               "The Monte Carlo draws each run's true class with these probabilities (the stated class "
               "with 1 − their sum) on a random stream of its own; 0 changes nothing",
               "§XI-f; assumption of each file (about 1 in 5 for slip-based classifiers, Müller et al. "
               "2003)"));
  return f;
}

std::vector<Field<gp::EnvelopeStep>> MakeTransitions() {
  using E = gp::EnvelopeStep;
  std::vector<Field<E>> f;
  f.push_back(
      Number<E>("at_m", "m", Position(), &E::at_m)
          .RangeNote("strictly greater than the previous transition's `at_m`")
          .Doc("at_k, the centre of the step along the road",
               "§V-A; assumption in the §X files: 175 m, the lead's braking point, so the lead brakes on ice "
               "and the ego crosses the step while braking (see their comments)"));
  f.back().range_note = ", strictly greater than the previous transition's `at_m`";
  f.push_back(
      Number<E>("width_m", "m", NonNegative(), &E::width_m)
          .Default(0.0)
          .Doc("width_k, the sigmoid scale. 0 is a hard step", "§V-A; assumption in the §X files: 5 m"));
  f.push_back(Number<E>("lower", "–", Open(0.0, 10.0), &E::lower)
                  .RangeNote(", and `lower <= upper`")
                  .Doc("μ_envL after the step", "ice 0.1 in §X (0.2 ± 0.1)"));
  f.push_back(
      Number<E>("upper", "–", Open(0.0, 10.0), &E::upper).Doc("μ_envU after the step", "ice 0.3 in §X"));
  return f;
}

std::vector<Field<gp::FrictionObservation>> MakeObservations() {
  using O = gp::FrictionObservation;
  std::vector<Field<O>> f;
  f.push_back(Number<O>("at_m", "m", Position(), &O::at_m)
                  .Doc("Position of the measurement (e.g. wheel slip under the ego, cloud data ahead)",
                       "(16), §V-B-a"));
  f.push_back(Number<O>("mu", "–", Open(0.0, 10.0), &O::mu).Doc("Measured friction coefficient", "(16)"));
  f.push_back(Number<O>("noise_std", "–", Positive(), &O::noise_std)
                  .Doc("Standard deviation of the measurement noise",
                       "(16); the paper gives no value, so the value is an assumption of each file"));
  return f;
}

// Display width of UTF-8 text (code points; the units use "–", "²", "³").
size_t Width(const std::string& s) {
  size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

std::string PadTo(const std::string& s, size_t width) {
  const size_t w = Width(s);
  return s + std::string(w < width ? width - w : 1, ' ');
}

template <class Owner>
std::string TextLines(const std::string& prefix, const std::vector<Field<Owner>>& fields) {
  std::string o;
  for (const Field<Owner>& f : fields) {
    std::string def = f.required() ? "required" : f.default_value ? ValueText(*f.default_value) : "";
    if (!f.default_note.empty()) def = f.default_note;
    o += PadTo(prefix + f.key, 44) + PadTo(f.unit, 13) + "default " + def + "; allowed " + RangeDoc(f) + "\n";
  }
  return o;
}

}  // namespace

const std::vector<TableSchema>& ScenarioTables() {
  static const std::vector<TableSchema> tables = MakeTables();
  return tables;
}

const TableSchema* FindTable(const std::string& name) {
  for (const TableSchema& t : ScenarioTables()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

const std::vector<Field<gp::EnvelopeStep>>& TransitionFields() {
  static const auto f = MakeTransitions();
  return f;
}

const std::vector<Field<gp::FrictionObservation>>& ObservationFields() {
  static const auto f = MakeObservations();
  return f;
}

const std::vector<Field<FrictionReport>>& ReportFields() {
  static const auto f = MakeReports();
  return f;
}

const std::vector<Field<FrictionAlternative>>& AlternativeFields() {
  static const auto f = MakeAlternatives();
  return f;
}

std::vector<std::string> KeysTableNames() {
  std::vector<std::string> names;
  for (const TableSchema& t : ScenarioTables()) {
    names.push_back(t.name);
    for (const auto& [key, row] : t.arrays) names.push_back(t.name + "." + key);
  }
  return names;
}

std::string KeysMarkdown(const std::string& table) {
  if (table == "friction.transitions") return MarkdownTable(TransitionFields());
  if (table == "friction.observations") return MarkdownTable(ObservationFields());
  if (table == "friction.reports") return MarkdownTable(ReportFields());
  if (table == "friction.alternatives") return MarkdownTable(AlternativeFields());
  const TableSchema* t = FindTable(table);
  if (!t) throw std::invalid_argument("no scenario table '" + table + "'");
  std::string o = MarkdownTable(t->fields);
  for (const auto& [key, row] : t->arrays) o += row + "\n";
  return o;
}

std::string KeysText() {
  std::string o;
  for (const TableSchema& t : ScenarioTables()) {
    o += "[" + t.name + "]" + (t.required ? " (required)" : "") + "\n";
    o += TextLines(t.name + ".", t.fields);
    if (t.name == "friction") {
      o += "[[friction.transitions]]\n" + TextLines("friction.transitions[].", TransitionFields());
      o += "[[friction.observations]]\n" + TextLines("friction.observations[].", ObservationFields());
      o += "[[friction.reports]]\n" + TextLines("friction.reports[].", ReportFields());
      o += "[[friction.alternatives]]\n" + TextLines("friction.alternatives[].", AlternativeFields());
    }
  }
  return o;
}

std::string UpdateGeneratedBlocks(const std::string& document) {
  const std::string open = "<!-- fasp keys --markdown ";
  const std::string close = "<!-- end of generated table -->";
  std::string out;
  size_t pos = 0;
  while (true) {
    const size_t b = document.find(open, pos);
    if (b == std::string::npos) break;
    const size_t name_end = document.find(" -->", b + open.size());
    if (name_end == std::string::npos) throw std::invalid_argument("unterminated generated-block marker");
    const std::string table = document.substr(b + open.size(), name_end - b - open.size());
    const size_t body = document.find('\n', name_end);
    const size_t e = document.find(close, name_end);
    if (body == std::string::npos || e == std::string::npos) {
      throw std::invalid_argument("generated block for '" + table + "' has no \"" + close + "\"");
    }
    out += document.substr(pos, body + 1 - pos);
    out += KeysMarkdown(table);
    out += close;
    pos = e + close.size();
  }
  out += document.substr(pos);
  return out;
}

}  // namespace fasp::sim::schema
