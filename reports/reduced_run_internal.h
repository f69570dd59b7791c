// The reduced-run notice: a report of fewer runs per row than the paper's
// (CI runs `fasp paper --runs 50`) says so on its first screen, with what it means for
// the Monte Carlo intervals, computed from the Wilson interval (reports/wilson.h) at our
// run count and at the paper's. Internal to reports/.
#pragma once

#include <cstdint>
#include <sstream>

#include "reports/paper_tables_internal.h"
#include "reports/report.h"

namespace fasp::reports::internal {

/// Runs per row of this report: provenance.json's runs_per_row, else the smallest row's.
/// 0 when there are no rows.
std::int64_t ReportRunsPerRow(const ReportInputs& in);

/// The paper's runs per row (the largest `runs` of its tables; 0 if none is given).
std::int64_t PaperRunsPerRow(const PaperTables& paper);

/// Writes <div class="reduced-run" id="reduced-run"> when ReportRunsPerRow < PaperRunsPerRow;
/// nothing otherwise.
void RenderReducedRunNotice(std::ostringstream& o, const ReportInputs& in, const PaperTables& paper);

}  // namespace fasp::reports::internal
