// The closed-loop estimation study (issue 17 §4, docs/estimation.md): the same Monte Carlo
// runs (run k seeded MixSeed(seed, k), as `fasp mc`) with and without estimation, paired
// on the same true road, and snapshots of the prior and posterior bands along the road
// as one run goes (for the report figure).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/run_log.h"
#include "sim/scenario.h"

namespace fasp::sim {

/// One arm (estimation off or on) of a scenario row.
struct StudyArm {
  int runs = 0;
  int hits = 0;
  double hit_rate = 0.0;
  /// Binomial standard error sqrt(p(1−p)/n) of hit_rate.
  double hit_rate_se = 0.0;
  /// AEB: mean speed at braking start [m/s]; ACC: NaN.
  double pre_braking_speed_mps = 0.0;
  /// ACC: mean gap when the lead starts braking [m]; AEB: NaN.
  double pre_braking_gap_m = 0.0;
  /// AEB: mean time to the end of the stop (V_f reached, or the stop point) [s]; ACC: NaN.
  double stop_time_s = 0.0;
  /// Mean m_lower at braking start (the bound the plan used) [-].
  double friction_bound = 0.0;
  /// Mean number of own observations per run: all, ABS, slip slope.
  double observations = 0.0;
  double abs_observations = 0.0;
  double slip_observations = 0.0;
  /// Calibration of the own observations in this closed loop: mean and root mean square
  /// of z = (μ̂ − truth(x)) / noise_std over all runs, per source (N(0, 1): 0 and 1;
  /// below 1: conservative). NaN without observations of that source.
  double abs_z_mean = 0.0, abs_z_rms = 0.0, slip_z_mean = 0.0, slip_z_rms = 0.0;
  /// Hits whose true braking work fell in the planner's α tail ("friction" hits).
  int friction_hits = 0;
  int fallback_steps = 0;
};

struct StudyRow {
  std::string label;
  double risk = 0.0;
  StudyArm off, on;
  /// Paired difference on − off of the pre-braking speed (AEB) or gap (ACC): mean and its
  /// standard error over runs where both are finite.
  double paired_diff = 0.0, paired_diff_se = 0.0;
  /// Paired difference of the stop time (AEB) [s].
  double paired_time_diff = 0.0, paired_time_diff_se = 0.0;
};

/// Runs `runs` runs of `scenario` twice: estimation off (no own observations, no fleet
/// reports: the paper's planner) and on (estimation.enabled = true; the file's reports
/// kept). Parallel over runs with `jobs` threads (<= 0: all cores); the result does not
/// depend on jobs.
StudyRow RunEstimationStudy(const Scenario& scenario, int runs, std::uint64_t seed, int jobs);

/// Non-empty when `scenario` runs estimation with the paper's full braking (braking_model
/// "paper"): the full-braking rule u = −g m_lower (§VII-D-2) brakes *less* once an ABS
/// observation of a low patch under the car lowers m_lower, while the road ahead may be
/// better; on Table II this raised the hit rate with estimation (docs/estimation.md). The
/// command line prints it as a warning where the user chooses the combination.
std::string EstimationBrakingCaveat(const Scenario& scenario);

/// Prior and posterior bands at one moment of a run.
struct BandSnapshot {
  double time_s = 0.0;
  double ego_m = 0.0;
  std::vector<double> s_m, prior_lower, prior_upper, posterior_lower, posterior_upper, posterior_mean;
  /// Observations available at time_s.
  std::vector<ObservationRecord> observations;
};

/// The bands m ± z_{1−α} σ (37)-(38) of the prior and of the posterior at `count` moments:
/// the start, then evenly spread from the first observation to the end of the run, on [from_m, to_m] with 241 points,
/// from a log recorded with estimation on (log.observations).
std::vector<BandSnapshot> PosteriorSnapshots(const Scenario& scenario, const RunLog& log, int count,
                                             double from_m, double to_m);

}  // namespace fasp::sim
