// What `fasp rare-event` writes: rare_event.json (the estimate, its interval, the
// cross-entropy levels, the proposal) and runs.csv (every run of every stage with its margin
// and importance weight).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "results/mc_summary.h"
#include "results/statistics.h"

namespace fasp::results {

struct RareEventLevel {
  double level_J_per_kg = 0.0;  // γ_j
  int runs = 0, elite = 0, hits = 0;
  std::vector<double> shift_after;
};

struct RareEventRow {
  /// "level 0", "level 1", ..., or "final".
  std::string stage;
  int run_index = 0;
  std::uint64_t seed = 0;
  bool ok = true, hit = false, friction_event = false;
  double margin_J_per_kg = 0.0;
  double log_weight = 0.0;
};

struct RareEventSummary {
  BatchInfo batch;
  std::string method;
  ProbabilityEstimate hit, friction_hit, controller_hit, friction_event;
  int runs = 0, runs_final = 0, runs_failed = 0;
  bool converged = true;
  int windows = 0, level_runs = 0;
  double elite_fraction = 0.0, defensive = 0.0;
  std::pair<double, double> stretch_m{0.0, 0.0};
  std::vector<RareEventLevel> levels;
  std::vector<double> final_shift;
};

/// One estimate of a table (a risk of --risk LIST, or a combination of a [[sweep]]).
struct RareEventTableRow {
  std::string label, dir;
  RareEventSummary summary;
};

nlohmann::ordered_json ToJson(const ProbabilityEstimate& e);
/// table.json: {"name", "rows": [{label, dir, <the row's rare_event.json>}]}.
nlohmann::ordered_json RareEventTableJson(const std::string& name,
                                          const std::vector<RareEventTableRow>& rows);
/// table.csv: one line a row (risk, the estimate, its interval, friction and controller hits).
std::string RareEventTableCsv(const std::vector<RareEventTableRow>& rows);
nlohmann::ordered_json ToJson(const RareEventSummary& s);
std::string RareEventRunsCsv(const std::vector<RareEventRow>& rows);

/// DIR/rare_event.json and DIR/runs.csv (DIR created; each file atomically).
void WriteRareEventFolder(const std::filesystem::path& dir, const RareEventSummary& summary,
                          const std::vector<RareEventRow>& rows);
/// DIR/table.json and DIR/table.csv of several estimates.
void WriteRareEventTable(const std::filesystem::path& dir, const std::string& name,
                         const std::vector<RareEventTableRow>& rows);
/// A table.json written by WriteRareEventTable, as its rows' labels, risks and estimates
/// (the fields the report shows). Throws FileError naming the file and the field.
struct RareEventTableEntry {
  std::string label, dir, name, method;
  double risk = 0.0;
  ProbabilityEstimate hit, friction_hit, controller_hit;
  int runs = 0;
  bool converged = true;
};
std::vector<RareEventTableEntry> ReadRareEventTable(const std::filesystem::path& file);

}  // namespace fasp::results
