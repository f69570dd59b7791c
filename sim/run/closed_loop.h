// One closed-loop run (Fig. 1): supervisor + MPC (or the RSS baseline) at the control
// rate, the vehicle plant at its own step with the command held between updates, the
// lead vehicle in ACC, the true friction realisation of the run, and the run's metrics.
//
// AEB (§IX, see assets/scenarios/aeb_damp_asphalt.toml): S* = cruise distance until the
// ego reaches braking_start_m, then S*(s) = stop_at_m − s (27). A hit: the speed has not
// dropped to V_f by the time the ego reaches stop_at_m; the impact speed is the speed
// there. ACC (§X): S* from the lead (28)-(29) at every update; a hit: the gap falls below
// Δd_min at any time; relative impact speed = ego − lead speed at that first sample.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "controller/supervisor.h"
#include "gp/friction_field.h"
#include "sim/run/run_log.h"
#include "sim/scenario/scenario.h"

namespace fasp::sim {

struct InnovationProposal;

struct RunOptions {
  /// Keep decimated plant samples and per-update records (with plans) in the log.
  bool keep_log = true;
  bool keep_plans = true;
  /// Solve times of every MPC update are appended here when non-null.
  std::vector<double>* solve_times_s = nullptr;
  /// Draw the truth's innovations from this importance-sampling proposal instead of the
  /// nominal N(0, I) (sim/studies/rare_event.h); nullptr: nominal.
  const InnovationProposal* proposal = nullptr;
};

/// Reusable per-thread runner: owns the supervisor and solver (allocated once).
class ClosedLoop {
 public:
  ClosedLoop(const Scenario& scenario, const gp::FrictionField& field);
  ~ClosedLoop();

  /// Runs on the run's truth (TruthOf).
  RunLog Run(std::uint64_t run_seed, int run_index, const RunOptions& options);
  /// Runs on a given truth.
  RunLog RunOn(const gp::FrictionProfile& truth, std::uint64_t run_seed, int run_index,
               const RunOptions& options);

  /// The truth of a run seed (its innovations from `proposal` when non-null).
  gp::FrictionProfile SampleTruth(std::uint64_t run_seed, const InnovationProposal* proposal = nullptr) const;
  /// The truth run `run_index` drives: the measured road run_index mod n when the scenario has
  /// measured roads (Scenario::measured_truth), else SampleTruth(run_seed, proposal). Throws
  /// std::invalid_argument for a proposal with measured roads (they have no random inputs).
  gp::FrictionProfile TruthOf(std::uint64_t run_seed, int run_index,
                              const InnovationProposal* proposal = nullptr) const;

 private:
  const Scenario& scenario_;
  const gp::FrictionField& field_;
  std::unique_ptr<controller::Supervisor> supervisor_;
  // Closed-loop estimation: the planning field, the prior conditioned on the
  // observations so far (own estimator, fleet reports); null when neither is on, so the
  // paper's runs are untouched.
  std::unique_ptr<gp::FrictionField> planning_field_;
  // Mixture prior (controller.prior_model = "mixture" with alternatives of nonzero
  // probability): each alternative's prior field, its planning field under estimation, and
  // the classes' prior probabilities (stated first). Empty otherwise.
  std::vector<std::unique_ptr<gp::FrictionField>> class_priors_, class_planning_fields_;
  std::vector<double> class_prior_weights_;
};

}  // namespace fasp::sim
