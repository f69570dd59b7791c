// `fasp paper` low-risk stage: the hit probability at α = 1e-3 and 1e-6 on the suite's
// Matérn damp AEB road (aeb_02) under the default braking model, by cross-entropy importance
// sampling
// (sim/studies/rare_event.h), into out_dir/rare_event/<road>/ (one folder per risk and table.csv|json)
// and out_dir/rare_event/low_risk.png, for the report's "Risk at low levels". A reduced
// budget (`--rare-event-runs` final runs, half as many per level); `fasp rare-event` is the
// full estimate.
#pragma once

#include "app/paper_pipeline.h"

namespace fasp::app {

/// Returns false when interrupted.
bool RunLowRisk(const PaperOptions& o);

}  // namespace fasp::app
