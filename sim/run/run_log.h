// What one closed-loop run leaves behind: decimated plant samples, one record per
// control update (with the MPC plan), and the run's metrics. render/ and reports/ read
// only this (MuJoCo's physics/scene split); nothing here knows about OpenGL or HTML.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gp/friction_sampler.h"
#include "results/run_record.h"

namespace fasp::sim {

/// Plant state sample (decimated; default every 10 ms).
struct PlantSample {
  double time_s = 0.0;
  double position_m = 0.0;  // ego front-axle-independent body position s
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;    // actual longitudinal acceleration
  double command_mps2 = 0.0;  // acceleration demand held from the controller
  double pitch_rad = 0.0;
  double front_load_N = 0.0;
  double rear_load_N = 0.0;
  double front_slip = 0.0;
  double rear_slip = 0.0;
  double true_mu_front = 0.0;  // true friction under the front axle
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
  results::ControlMode mode = results::ControlMode::kTail;
  results::SolverStatus status = results::SolverStatus::kNone;  // kNone: no solve attempted
  bool fallback = false;
  int iterations = 0;
  double solve_time_s = 0.0;
  double available_distance_m = 0.0;  // S*_eff
  bool has_tail = false;
  double tail_from_m = 0.0, tail_to_m = 0.0;
  double tail_work_mean_J_per_kg = 0.0, tail_work_std_J_per_kg = 0.0;
  double terminal_speed_bound_mps = 0.0;
  std::vector<PlanNode> plan;  // empty for full braking / baseline
  /// Closed-loop estimation only (empty otherwise): the planning posterior's bounds
  /// m_lower (37) and m_upper (38) at this update on [s − 20 m, s + 100 m] (the frames' road).
  std::vector<double> posterior_s_m, posterior_lower, posterior_upper;
};

// What a run produces for the batch lives in the results module (one schema for sim,
// reports and app).
using results::FallbackReasons;
using results::HitCause;
using results::RunMetrics;

/// A friction observation that conditioned the planning posterior.
struct ObservationRecord {
  double time_s = 0.0;  // when it became available (reports: 0)
  double at_m = 0.0;
  double mu = 0.0;
  double noise_std = 0.0;  // as stated when it became available
  std::string source;      // "abs", "slip_slope", "report"
};

struct RunLog {
  std::string scenario_name;
  std::uint64_t seed = 0;
  int run_index = 0;
  gp::FrictionProfile true_friction;  // the realisation this run drove on
  std::vector<PlantSample> samples;
  std::vector<ControlRecord> controls;
  RunMetrics metrics;
  /// Closed-loop estimation only: every observation of the run, in order of arrival.
  std::vector<ObservationRecord> observations;
  /// AEB: time at which the run ended (V_f reached before the stop point, or the stop
  /// point reached) [s]; ACC: NaN.
  double stop_time_s = 0.0;
  /// Mixture prior (docs/misclassification.md): the run's true class (0 the stated one, 1 + i
  /// alternative i; sim::TrueClassOf) and, with keep_log, the class probabilities the planner
  /// used at each control update (position, probabilities in class order). Not written to
  /// the run's files.
  int true_class = 0;
  std::vector<std::pair<double, std::vector<double>>> class_probabilities;
};

}  // namespace fasp::sim
