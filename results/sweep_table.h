// The table of a sweep (table.json, table.csv): one row per combination with its folder,
// its sweep values and its batch summary — results only. The rows' timings are a separate
// file (table_timing.json, SweepTiming), so table.json is byte-identical for the same
// seed whatever the job count, rank count or sharding, and across two identical runs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "results/mc_summary.h"
#include "results/mc_timing.h"

namespace fasp::results {

struct SweepRow {
  std::string label;
  std::string dir;  // relative to the table folder
  /// Sweep key → value for this combination.
  nlohmann::ordered_json values = nlohmann::ordered_json::object();
  McSummary summary;
  bool operator==(const SweepRow&) const = default;
};

struct SweepTable {
  std::string name;
  std::string title;
  std::string scenario_file;  // relative to the table folder; "" when not recorded
  std::vector<std::string> sweep_keys;
  std::vector<SweepRow> rows;
  bool operator==(const SweepTable&) const = default;
  /// One line per row (label, runs, hits, hit rate and interval, risk).
  std::string BriefReport() const;
};

struct SweepTimingRow {
  std::string label, dir;
  McTiming timing;
  bool operator==(const SweepTimingRow&) const = default;
};

struct SweepTiming {
  std::string name;
  std::vector<SweepTimingRow> rows;
  bool operator==(const SweepTiming&) const = default;
};

/// with_summaries = false: the table's shape only (a shard manifest).
nlohmann::ordered_json ToJson(const SweepTable& table, bool with_summaries = true);
/// table.csv text (header + one line per row).
std::string TableCsv(const SweepTable& table);
/// Throws FileError naming the file and key (rows[i].dir must be a relative path inside
/// the folder).
SweepTable SweepTableFromJson(const nlohmann::ordered_json& j, const std::filesystem::path& file);
SweepTable ReadSweepTable(const std::filesystem::path& file);

nlohmann::ordered_json ToJson(const SweepTiming& timing);
SweepTiming SweepTimingFromJson(const nlohmann::ordered_json& j, const std::filesystem::path& file);
SweepTiming ReadSweepTiming(const std::filesystem::path& file);

}  // namespace fasp::results
