// The verdicts in the forms CI systems read: a Markdown summary short enough for
// a job summary or a merge-request comment (the verdict table, the calibration pool and, with
// a baseline, the rows that changed), and JUnit XML with one test case per verdict-table row,
// calibration row and calibration pool (failed = exceeded), which GitLab and Jenkins list as
// checks. Internal to reports/; the public entry points are in report.h.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "reports/baseline_compare_internal.h"
#include "reports/calibration_section_internal.h"
#include "reports/paper_tables_internal.h"
#include "reports/report.h"
#include "reports/wilson.h"

namespace fasp::reports::internal {

/// One row of the report's verdict table.
struct VerdictRow {
  std::string table_folder;  // "table1" ("" for a single table)
  std::string table_label;   // the verdict table's short name ("Table I")
  std::string table_heading;
  std::string row;
  std::string controller;
  double risk = 0.0;
  std::int64_t hits = 0, runs = 0;
  Interval ci;
  Verdict verdict = Verdict::kMet;
  /// The paper's published hit rate of the paired row and its verdict (n = the paper's runs).
  std::optional<double> paper_rate;
  std::optional<Verdict> paper_verdict;
  /// The batch's wall time (timing.json) [s].
  double wall_time_s = 0.0;
};

/// What both forms show, read once.
struct CiSummaryData {
  /// The verdict table as the HTML report shows it.
  std::vector<VerdictRow> rows;
  /// calibration/calibration.json's rows (null without a suite) and their pools.
  nlohmann::json calibration;
  std::vector<CalibrationPool> pools;
};

/// The verdict rows (reports/report.cpp) and the calibration suite of `inputs`.
CiSummaryData CollectCiSummaryData(const ReportInputs& inputs, const internal::PaperTables& paper);

/// The Markdown summary. `comparison`: the baseline's, or null.
std::string VerdictMarkdown(const ReportInputs& inputs, const CiSummaryData& data,
                            const Comparison* comparison, const std::string& title);

/// The JUnit XML document.
std::string VerdictJunit(const CiSummaryData& data, const std::string& title);

}  // namespace fasp::reports::internal
