// Two report sections: Table III (the direction of each scenario factor's effect on
// the hit rate, computed from our Table II/IV rows beside the paper's stated direction, with
// a verdict per factor) and the sensitivity of the ACC hit rate to the parameters the paper
// does not give (out_dir/sensitivity/, written by `fasp paper`). Internal to reports/.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "reports/report.h"

namespace fasp::reports::internal {

/// One factor of Table III as computed from our rows.
struct FactorEffect {
  std::string factor;
  std::string paper_effect;  // "↑", "↓", ...
  int paper_sign = 0;        // +1 / −1
  std::string paper_text;
  /// Row pairs that differ only in the factor: label, our hit rates (from, to) and runs.
  struct Pair {
    std::string label;
    double from_rate = 0.0, to_rate = 0.0;
    std::int64_t from_runs = 0, to_runs = 0;
    double paper_from = NAN, paper_to = NAN;  // the paper's hit rates [-] (NaN if none)
  };
  std::vector<Pair> pairs;
  /// Pooled difference (mean of the pair differences) and its z score (two-proportion).
  double delta = 0.0, z = 0.0;
  double paper_delta = NAN;
  /// "agrees", "agrees in direction, not significant", "disagrees", "no rows".
  std::string verdict;
};

/// The factors listed under "table3" in the paper tables text, computed from `in`.
std::vector<FactorEffect> ComputeTable3(const ReportInputs& in, const std::string& paper_tables_text,
                                        const std::string& source_name);

/// <section id="table3">; nothing when the paper tables have no "table3".
void RenderTable3Section(std::ostringstream& o, const ReportInputs& in, const std::string& paper_tables_text,
                         const std::string& source_name);

/// <section id="rss-reading">: the reading of (41)-(44) Table IV uses and why, with the
/// hit rate of every reading (table4_rss_readings); nothing without table4 rows.
void RenderRssReadingSection(std::ostringstream& o, const ReportInputs& in);

/// <section id="sensitivity"> from in.source_dir/sensitivity/sensitivity.json; a short note
/// when it is absent.
void RenderSensitivitySection(std::ostringstream& o, const ReportInputs& in);

/// Files the sensitivity section links (relative to in.source_dir), for copying.
std::vector<std::string> SensitivityFiles(const ReportInputs& in);

}  // namespace fasp::reports::internal
