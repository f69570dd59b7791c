// Scene builders (MuJoCo's mjv_updateScene): turn sim's run logs, the
// scenario and gp's field into the plain data of scene/scene.h that render/ draws. Every
// GP evaluation and every band the figures and frames show is computed here, once.
#pragma once

#include <vector>

#include "scene/scene.h"
#include "sim/run/run_log.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/calibration.h"
#include "sim/studies/friction_survey.h"

namespace fasp::scene {

/// Fig. 2: the survey's prior bounds, the posterior (16) conditioned on the bins (mean ±
/// z σ at 95 %), prior mean and truth on 600 points over the surveyed stretch (up to 25 m
/// beyond the last bin), and the bins with ±z·s.e. bars. Throws std::invalid_argument for
/// an empty survey truth.
GpRegressionScene BuildGpRegressionScene(const sim::SurveyResult& survey);

/// Fig. 3 from an AEB log recorded with plans. Throws std::invalid_argument without samples.
AebRunScene BuildAebRunScene(const sim::RunLog& log, const sim::Scenario& scenario);

/// Fig. 4 from an ACC log: five snapshots evenly spaced in time, each with the posterior
/// bounds (37)-(38) of the prior field (camera confidence (11)-(12)) over the view distance.
/// Throws std::invalid_argument with fewer than 5 samples.
AccRunScene BuildAccRunScene(const sim::RunLog& log, const sim::Scenario& scenario);

/// The video frame at simulated time t_s (the last sample and control update at or before
/// it). The log must have samples.
FrameScene BuildFrameScene(const sim::RunLog& log, const sim::Scenario& scenario, double t_s);

/// Closed-loop estimation: `count` moments evenly spread over a run recorded with
/// estimation on, each with the prior and posterior bands (37)-(38) on [from_m, to_m]
/// (sim::PosteriorSnapshots). Throws std::invalid_argument without samples.
EstimationScene BuildEstimationScene(const sim::RunLog& log, const sim::Scenario& scenario, int count,
                                     double from_m, double to_m, std::string title);

/// A run's frames: BuildFrameScene on a log and scenario that must outlive it.
class RunFrameSource final : public FrameSource {
 public:
  /// Throws std::invalid_argument when the log has no plant samples.
  RunFrameSource(const sim::RunLog& log, const sim::Scenario& scenario);
  double end_time_s() const override;
  FrameScene At(double t_s) const override;

 private:
  const sim::RunLog& log_;
  const sim::Scenario& scenario_;
};

/// The calibration suite's rows as figure points.
std::vector<CalibrationSuitePoint> BuildCalibrationSuitePoints(const std::vector<sim::CalibrationRow>& rows);

}  // namespace fasp::scene
