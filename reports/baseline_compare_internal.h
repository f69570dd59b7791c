// A report that compares: every row of our run beside the same row of a
// baseline run (an older commit's `fasp paper` / `fasp mc` output), with a change flagged
// only when it is beyond Monte Carlo error:
//  - hit rates: the two-proportion z-test, z = (p̂₁ − p̂₂) / sqrt(p̄(1 − p̄)(1/n₁ + 1/n₂)),
//    p̄ = (h₁ + h₂)/(n₁ + n₂) (pooled under "no change");
//  - means (speeds, gaps, friction bound, jerk): the difference of means over its standard
//    error, z = (m₁ − m₂) / sqrt(s₁²/n₁ + s₂²/n₂), with s the sample standard deviation of the
//    row's runs (runs.csv).
// A cell is "changed" when |z| > z_threshold. Identical inputs (same commit, same seeds)
// give z = 0 in every cell, so an unchanged commit shows no change at all. Internal to
// reports/.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "reports/report.h"

namespace fasp::reports::internal {

/// Default |z| above which a change is flagged. Assumption (the paper gives none): 3.0,
/// two-sided p ≈ 0.0027 per cell, so a report of ~100 compared cells flags on average
/// fewer than 0.3 cells of an unchanged distribution run with other seeds. Same seeds make
/// the two runs paired (positively correlated), which makes the unpaired tests used here
/// conservative, never anti-conservative.
inline constexpr double kBaselineZThreshold = 3.0;

/// Sample statistics of one metric over a row's runs.
struct SampleStats {
  std::int64_t n = 0;
  double mean = 0.0;
  double std = 0.0;  // sample standard deviation (n − 1); 0 when n < 2
};

/// Per-run samples of a row's metrics from runs.csv, keyed by the summary.json field they
/// average ("pre_braking_speed_kph_mean", "impact_speed_kph_mean" over hits, ...). Columns
/// absent from the file give no entry. Throws ReportError "<file>:<line>: ..." for a
/// malformed line.
std::map<std::string, SampleStats> ReadRowSamples(const std::filesystem::path& runs_csv,
                                                  const std::string& mode);

/// z of the two-proportion test (ours − baseline); 0 when both rates are equal.
double TwoProportionZ(std::int64_t hits1, std::int64_t n1, std::int64_t hits2, std::int64_t n2);

/// Fewer samples than this on a side: a difference of means is not tested (the normal
/// approximation with estimated standard deviations is anti-conservative for tiny n; at
/// n = 10, |z| > 3 is still p < 0.02 under Student's t with 9 degrees of freedom).
/// Assumption, not from the paper.
inline constexpr std::int64_t kMinSamplesForMeanTest = 10;

/// z of the difference of means (ours − baseline): 0 for equal means; ±infinity when both
/// standard errors are zero and the means differ (no Monte Carlo error: any difference is
/// a change); nullopt when a side has no samples, or fewer than kMinSamplesForMeanTest
/// while the means differ.
std::optional<double> MeanDifferenceZ(const SampleStats& ours, const SampleStats& base);

struct CellCompare {
  std::string field;  // summary.json field
  std::string label;  // column heading
  std::string unit;
  int decimals = 1;
  double scale = 1.0;  // display = value × scale
  std::optional<double> ours, base;
  std::optional<double> z;  // nullopt = not testable (no samples on a side)
  std::string test;         // "two-proportion" | "difference of means" | why not tested
  bool identical = false;
  bool changed = false;
};

struct RowCompare {
  std::string table;  // folder ("table1") or name
  std::string label;
  bool in_ours = true, in_base = true;
  std::vector<CellCompare> cells;
  bool changed() const;
};

struct Comparison {
  std::filesystem::path baseline_dir;
  std::optional<Provenance> ours_provenance, baseline_provenance;
  double z_threshold = kBaselineZThreshold;
  std::vector<RowCompare> rows;  // our rows in table order, then rows only in the baseline
  int compared_rows = 0, changed_rows = 0, changed_cells = 0, ours_only = 0, baseline_only = 0;
  bool seeds_differ = false;
};

/// Compares `ours` with `base` row by row (rows paired by table folder and row label).
/// Reads each row's runs.csv under ours.source_dir / base.source_dir.
Comparison CompareWithBaseline(const ReportInputs& ours, const ReportInputs& base,
                               double z_threshold = kBaselineZThreshold);

/// "3 rows changed beyond MC error (|z| > 3) of 12 compared with the baseline ..." (plain text).
std::string ComparisonSummaryLine(const Comparison& c);

/// The summary banner at the top of the report (HTML).
void RenderBaselineBanner(std::ostringstream& o, const Comparison& c);

/// The section <section id="baseline"> with every row and cell (HTML).
void RenderBaselineSection(std::ostringstream& o, const Comparison& c);

}  // namespace fasp::reports::internal
