// `fasp paper` sensitivity stage (issue 12 §3): the paper does not give the snow → ice
// position, S_view, τ_av, Δd_min, the control rate or where full braking takes over in
// practice, and the ACC hit rates depend on them. For each, a few values around the one
// the scenario files use, with few runs per point, for the rows that carry the paper's
// conclusions (lead upper vs mean; camera 60 % vs 100 %; no buffer vs buffer), into
// out_dir/sensitivity/ (sensitivity.json and one PNG per parameter) for the report.
#pragma once

#include "app/paper_pipeline.h"

namespace fasp::app {

/// Runs per point used by `fasp paper` for `runs` per table row (≈ runs / 25, >= 10).
int SensitivityRunsPerPoint(int runs);

/// Runs the sweeps; returns false when interrupted.
bool RunSensitivity(const PaperOptions& o);

}  // namespace fasp::app
