// Report section "When the road-surface class is wrong" (docs/misclassification.md): the
// misclassification study of `fasp misclass --out DIR/misclass` from misclass/misclass.json —
// hit rate against α, stated against mixture planner, with and without estimation, per
// misclassification rate, the pre-braking speed of correctly and wrongly classified runs —
// and the figure misclass/class_posterior.png. Rendered only when the folder holds the study,
// so reports of other runs are unchanged. Internal to reports/.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "reports/report.h"

namespace fasp::reports::internal {

/// <section id="misclassification">; nothing without misclass/misclass.json, a note naming
/// the file when it cannot be read.
void RenderMisclassSection(std::ostringstream& o, const ReportInputs& in);

/// The files the section links (relative to the input folder), for copying.
std::vector<std::string> MisclassFiles(const ReportInputs& in);

}  // namespace fasp::reports::internal
