// What one closed-loop run leaves behind: decimated plant samples, one record per
// control update (with the MPC plan), and the run's metrics. render/ and reports/ read
// only this (MuJoCo's physics/scene split); nothing here knows about OpenGL or HTML.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gp/friction_sampler.h"

namespace fasp::sim {

/// Plant state sample (decimated; default every 10 ms).
struct PlantSample {
  double time_s = 0.0;
  double position_m = 0.0;       // ego front-axle-independent body position s
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;       // actual longitudinal acceleration
  double command_mps2 = 0.0;     // acceleration demand held from the controller
  double pitch_rad = 0.0;
  double front_load_N = 0.0;
  double rear_load_N = 0.0;
  double front_slip = 0.0;
  double rear_slip = 0.0;
  double true_mu_front = 0.0;    // true friction under the front axle
  double true_mu_rear = 0.0;
  bool abs_active = false;
  // ACC only (NaN otherwise).
  double lead_position_m = 0.0;
  double lead_speed_mps = 0.0;
  double gap_m = 0.0;
};

/// One MPC plan node (road position s = ego + ρ_i).
struct PlanNode {
  double s_m = 0.0;
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
  double command_mps2 = 0.0;  // NaN at the last node
  double slack = 0.0;         // NaN at the last node
  double mu_lower = 0.0;      // m_lower used at this node
};

struct ControlRecord {
  double time_s = 0.0;
  double position_m = 0.0;
  double speed_mps = 0.0;
  double command_mps2 = 0.0;
  std::string mode;               // "tail", "in_horizon_stop", "full_braking", "rss"
  std::string status;             // solver status string ("solved", ...) or "none"
  bool fallback = false;
  int iterations = 0;
  double solve_time_s = 0.0;
  double available_distance_m = 0.0;  // S*_eff
  bool has_tail = false;
  double tail_from_m = 0.0, tail_to_m = 0.0;
  double tail_work_mean_J_per_kg = 0.0, tail_work_std_J_per_kg = 0.0;
  double terminal_speed_bound_mps = 0.0;
  std::vector<PlanNode> plan;     // empty for full braking / baseline
};

/// Why the supervisor fell back to full braking, per control update (issue 13 §4).
/// The counts sum to RunMetrics::fallback_steps.
struct FallbackReasons {
  int proven_infeasible = 0;  // the supervisor proved the problem infeasible (no solve)
  int solver_infeasible = 0;  // the solver reported infeasible
  int iteration_limit = 0;    // iteration or time budget exhausted
  int non_finite = 0;         // NaN/Inf in the data, the iterates or the plan
  int other = 0;              // any other solver failure
};

struct RunMetrics {
  bool hit = false;
  double pre_braking_speed_mps = 0.0;   // AEB: speed at braking start; ACC: NaN
  double impact_speed_mps = 0.0;        // AEB: speed at the stop point; ACC: relative speed at first violation
  double pre_braking_gap_m = 0.0;       // ACC: gap when the lead starts braking
  double friction_bound = 0.0;          // m_lower used at braking start
  double true_mu_min = 0.0, true_mu_mean = 0.0;
  double rms_jerk_mps3 = 0.0, p95_abs_jerk_mps3 = 0.0;
  int solver_failures = 0;
  int fallback_steps = 0;
  FallbackReasons fallback_reasons;
  double solve_time_s_total = 0.0;
  // Hit attribution (issue 11). The braking segment is where the stop had to happen:
  // AEB [braking_start_m, stop_at_m]; ACC from the ego's position when the lead starts
  // braking to where the lead actually reaches V_f minus Δd_min. The quantile is the
  // planner's W_q = m_W − z_{1−α} σ_W (25) of the friction work over that segment as
  // predicted at its start (camera from the ego there; ACC: to the lead's predicted stop
  // point (28)-(29)). friction_event: the true work fell below the quantile — an outcome
  // in the α tail the user accepted (P <= α by construction). A hit with a friction
  // event is a "friction" hit, without one a "controller" hit.
  double braking_work_true_J_per_kg = 0.0;
  double braking_work_quantile_J_per_kg = 0.0;
  bool friction_event = false;
};

/// "friction", "controller", or "" when the run did not hit.
inline const char* HitCause(const RunMetrics& m) {
  return !m.hit ? "" : (m.friction_event ? "friction" : "controller");
}

struct RunLog {
  std::string scenario_name;
  std::uint64_t seed = 0;
  int run_index = 0;
  gp::FrictionProfile true_friction;  // the realisation this run drove on
  std::vector<PlantSample> samples;
  std::vector<ControlRecord> controls;
  RunMetrics metrics;
};

}  // namespace fasp::sim
