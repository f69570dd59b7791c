// The closed-loop estimation study (docs/estimation.md): the same Monte Carlo
// runs (run k seeded MixSeed(seed, k), as `fasp mc`) with and without estimation, paired
// on the same true road, and snapshots of the prior and posterior bands along the road
// as one run goes (for the report figure).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/run/run_log.h"
#include "sim/scenario/scenario.h"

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

/// How RunEstimationStudy scores the planning posterior against each run's true road (the
/// sampled one, or the measured one of `[truth] profile_csv` / `profiles_dir`).
struct TruthScoreOptions {
  /// The road ahead scored at a moment: [ego, ego + ahead_m] at 1 m spacing [m]. >= 1.
  double ahead_m = 50.0;
  /// A moment every step_m of the ego's travel, from its start to the end of the run [m]. > 0.
  double step_m = 5.0;
  /// The root mean square error below which the posterior mean counts as settled [-]. > 0.
  double threshold = 0.05;
  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// The estimator against the truth, over the "on" arm's runs: at every moment the posterior
/// (16) the planner had — the file's observations, the own observations and reports that had
/// arrived (a report with its noise at that time) — against the true μ on the road ahead.
struct TruthScore {
  /// (run, moment) pairs and points scored.
  long moments = 0;
  long points = 0;
  /// Root mean square of (mean − truth) over every point: of the prior (the file's
  /// observations only) and of the posterior.
  double prior_rmse = 0.0;
  double posterior_rmse = 0.0;
  /// Mean and standard deviation of z = (posterior mean − truth) / posterior std over every
  /// point (a calibrated posterior: 0 and 1; a spread below 1: conservative). Points of zero
  /// posterior std (a degenerate envelope) are left out.
  double z_mean = 0.0;
  double z_std = 0.0;
  /// Runs whose error (root mean square over the road ahead) stays below the threshold from
  /// some moment to the end of the run, and the ego's travel to that moment: its median over
  /// those runs (NaN when none) [m]. A run settled from its first moment counts 0 m.
  int settled_runs = 0;
  double settle_distance_median_m = 0.0;
};

struct StudyRow {
  std::string label;
  double risk = 0.0;
  /// "sampled", or "measured (n profiles)".
  std::string truth;
  StudyArm off, on;
  TruthScore score;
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
StudyRow RunEstimationStudy(const Scenario& scenario, int runs, std::uint64_t seed, int jobs,
                            const TruthScoreOptions& score = {});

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
/// the start, then evenly spread from the first observation to the end of the run, on [from_m, to_m] with 241
/// points, from a log recorded with estimation on (log.observations).
std::vector<BandSnapshot> PosteriorSnapshots(const Scenario& scenario, const RunLog& log, int count,
                                             double from_m, double to_m);

}  // namespace fasp::sim
