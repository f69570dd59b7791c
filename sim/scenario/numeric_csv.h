// Numeric CSV files that a scenario names (friction.observations_csv, truth.profile_csv):
// a header line naming the columns, then one row of numbers per line. Lines whose first
// non-blank character is '#' and blank lines are skipped; on a data line, text from '#' on is
// a comment. Values are separated by commas; blanks around them are ignored; numbers are read
// exactly as the TOML reader reads them (correctly rounded decimal to double), so a value in
// a CSV file and the same text in a scenario file give the same double.
//
// Errors (ScenarioError, exit 2) name file:line:column, the column and the value:
//   fleet.csv:12:9: column 'mu': value "abc" is not a number
//   fleet.csv:13:9: column 'mu': value -0.1 is out of range; allowed (0, 10)
#pragma once

#include <string>
#include <vector>

#include "sim/scenario/options_schema.h"

namespace fasp::sim {

/// One column the file may have.
struct CsvColumn {
  std::string name;
  bool required = true;
  /// Allowed values; a value outside is an error at its line and column.
  schema::Range range;
  /// Appended to the range in messages ("", ", and strictly increasing", ...).
  std::string range_note;
};

/// The rows of a file, values in the order of the columns asked for (NaN for an absent
/// optional column).
struct CsvRows {
  /// Which of the columns asked for the header has.
  std::vector<bool> present;
  std::vector<std::vector<double>> rows;
  /// The line of each row and the column of each of its values (1-based; 0 for an absent
  /// column), for errors found after reading.
  std::vector<int> lines;
  std::vector<std::vector<int>> value_columns;
  /// "file:line:column: column 'name': " of value k of row i.
  std::string Where(const std::string& file, size_t row, size_t k,
                    const std::vector<CsvColumn>& columns) const;
};

/// Reads `text` (the file `file`, as named in messages). Throws ScenarioError for a missing,
/// unknown or repeated column in the header, a row with the wrong number of values, a value
/// that is not a number or is out of its column's range.
CsvRows ParseNumericCsv(const std::string& text, const std::string& file,
                        const std::vector<CsvColumn>& columns);

/// "at_m,mu,noise_std[,age_s]": the header the columns describe (optional ones in brackets).
std::string CsvHeaderText(const std::vector<CsvColumn>& columns);

}  // namespace fasp::sim
