// `fasp paper` sensitivity stage: the paper does not give the snow → ice
// position, S_view, τ_av, Δd_min, the control rate or where full braking takes over in
// practice, and the ACC hit rates depend on them. For each, a few values around the one
// the scenario files use, with few runs per point, for the rows that carry the paper's
// conclusions (lead upper vs mean; camera 60 % vs 100 %; no buffer vs buffer), into
// out_dir/sensitivity/ (sensitivity.json and one PNG per parameter) for the report. Every point runs with the
// tables' seed, so run k of every point has the same random numbers: each point is compared run by run with
// its series' point at the chosen value (the difference of hit rates with Tango's paired
// score interval, of impact speeds with a paired t interval), and the ordering question
// compares the first two series run by run at each value.
#pragma once

#include "app/paper_pipeline.h"

namespace fasp::app {

/// The base runs per point used by `fasp paper` for `runs` per table row (≈ runs / 25,
/// >= 10); a panel runs a multiple of it (Parameter::runs_factor in the .cpp).
int SensitivityRunsPerPoint(int runs);

/// Runs the sweeps; returns false when interrupted.
bool RunSensitivity(const PaperOptions& o);

}  // namespace fasp::app
