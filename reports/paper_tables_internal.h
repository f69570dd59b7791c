// The paper's published Tables I, II and IV (assets/paper/tables.json) and the rule that
// pairs a paper row with a row of our sweep by its sweep values. Internal to reports/.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/report.h"

namespace fasp::reports::internal {

struct PaperColumn {
  std::string field;  // summary.json field it compares with
  std::string label;
  std::string unit;    // display unit ("%" for hit rates)
  double scale = 1.0;  // our value × scale = display value
  int decimals = 1;
  std::string diff_unit;  // unit of the difference ("pp" for percentage points); "" = unit
};

struct PaperRow {
  std::string label;
  nlohmann::json match;   // key → value (or array of accepted values)
  nlohmann::json values;  // column field → published value, display units
};

struct PaperTable {
  std::string name, ref, caption;
  std::int64_t runs = 0;
  std::vector<PaperColumn> columns;
  std::vector<PaperRow> rows;
  std::vector<std::string> notes;
};

struct PaperTables {
  std::string about;
  std::map<std::string, PaperTable> tables;  // by table name ("table1")
};

/// Parses tables.json text; throws ReportError naming `source_name` for a corrupt file.
PaperTables ParsePaperTables(const std::string& text, const std::string& source_name);

/// The copy of assets/paper/tables.json compiled into the library.
const char* EmbeddedPaperTablesJson();
const char* EmbeddedReportCss();
const char* EmbeddedReportJs();

/// Our row's value for a match key: sweep values, then summary parameters, then (undotted
/// keys) summary top-level fields, then the unique sweep/parameter key whose last dotted
/// component equals the key's last component. Parameter strings holding JSON text
/// ("0.6", "true", "\"upper\"") are decoded.
std::optional<nlohmann::json> LookupRowValue(const TableRow& row, const std::string& key);

/// Paper value vs ours: numbers within 1e-9 (relative), strings equal, booleans equal to
/// booleans or to "true"/"yes" and "false"/"no". An array on the paper side lists
/// accepted alternatives.
bool MatchValue(const nlohmann::json& paper, const nlohmann::json& ours);

/// Indices of the paper rows whose every match key equals our row's value.
std::vector<std::size_t> MatchingPaperRows(const PaperTable& table, const TableRow& row);

}  // namespace fasp::reports::internal
