#include "sim/scenario/numeric_csv.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>

#include "sim/scenario/scenario.h"

namespace fasp::sim {
namespace {

bool Blank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

/// One comma-separated field of a line: its text (blanks trimmed) and 1-based column.
struct Cell {
  std::string_view text;
  int column = 1;
};

/// The cells of a line with its comment removed; empty when the line holds nothing.
std::vector<Cell> Cells(std::string_view line) {
  if (const size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
  size_t end = line.size();
  while (end > 0 && Blank(line[end - 1])) --end;
  line = line.substr(0, end);
  std::vector<Cell> cells;
  size_t first = 0;
  while (first < line.size() && Blank(line[first])) ++first;
  if (first == line.size()) return cells;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    const size_t stop = comma == std::string_view::npos ? line.size() : comma;
    size_t a = start, b = stop;
    while (a < b && Blank(line[a])) ++a;
    while (b > a && Blank(line[b - 1])) --b;
    cells.push_back({line.substr(a, b - a), static_cast<int>((a < b ? a : start) + 1)});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

std::string At(const std::string& file, int line, int column) {
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

/// The double of a decimal number (an optional sign, digits, '.', an exponent); *ok is false
/// when the text is not one.
double ToNumber(std::string_view t, bool* ok) {
  *ok = false;
  if (t.empty()) return 0.0;
  bool negative = false;
  if (t.front() == '+' || t.front() == '-') {
    negative = t.front() == '-';
    t.remove_prefix(1);
  }
  // from_chars would also take "inf", "nan" and hexadecimal forms; a number here starts
  // with a digit or a point.
  if (t.empty() || !(std::isdigit(static_cast<unsigned char>(t.front())) || t.front() == '.')) return 0.0;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v, std::chars_format::general);
  if (ec != std::errc() || ptr != t.data() + t.size()) return 0.0;
  *ok = true;
  return negative ? -v : v;
}

}  // namespace

std::string CsvRows::Where(const std::string& file, size_t row, size_t k,
                           const std::vector<CsvColumn>& columns) const {
  return At(file, lines[row], value_columns[row][k]) + ": column '" + columns[k].name + "': ";
}

std::string CsvHeaderText(const std::vector<CsvColumn>& columns) {
  std::string o;
  for (const CsvColumn& c : columns) {
    if (c.required) {
      o += (o.empty() ? "" : ",") + c.name;
    } else {
      o += "[," + c.name + "]";
    }
  }
  return o;
}

CsvRows ParseNumericCsv(const std::string& text, const std::string& file,
                        const std::vector<CsvColumn>& columns) {
  CsvRows out;
  out.present.assign(columns.size(), false);
  std::vector<int> of_cell;  // header position -> column asked for
  bool have_header = false;
  int line_no = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t nl = text.find('\n', pos);
    const std::string_view line(text.data() + pos, (nl == std::string::npos ? text.size() : nl) - pos);
    pos = nl == std::string::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    const std::vector<Cell> cells = Cells(line);
    if (cells.empty()) continue;
    if (!have_header) {
      have_header = true;
      for (const Cell& c : cells) {
        int found = -1;
        for (size_t k = 0; k < columns.size(); ++k) {
          if (columns[k].name == c.text) found = static_cast<int>(k);
        }
        if (found < 0) {
          throw ScenarioError(At(file, line_no, c.column) + ": unknown column '" + std::string(c.text) +
                              "' in the header (expected " + CsvHeaderText(columns) + ")");
        }
        if (out.present[found]) {
          throw ScenarioError(At(file, line_no, c.column) + ": column '" + std::string(c.text) +
                              "' appears twice in the header");
        }
        out.present[found] = true;
        of_cell.push_back(found);
      }
      for (size_t k = 0; k < columns.size(); ++k) {
        if (columns[k].required && !out.present[k]) {
          throw ScenarioError(At(file, line_no, 1) + ": the header has no column '" + columns[k].name +
                              "' (expected " + CsvHeaderText(columns) + ")");
        }
      }
      continue;
    }
    if (cells.size() != of_cell.size()) {
      throw ScenarioError(At(file, line_no, 1) + ": expected " + std::to_string(of_cell.size()) +
                          " comma-separated values (as the header names), got " +
                          std::to_string(cells.size()));
    }
    std::vector<double> row(columns.size(), std::numeric_limits<double>::quiet_NaN());
    std::vector<int> at(columns.size(), 0);
    for (size_t i = 0; i < cells.size(); ++i) {
      const CsvColumn& col = columns[static_cast<size_t>(of_cell[i])];
      const std::string where = At(file, line_no, cells[i].column) + ": column '" + col.name + "': ";
      bool ok = false;
      const double v = ToNumber(cells[i].text, &ok);
      if (!ok) {
        throw ScenarioError(where + "value \"" + std::string(cells[i].text) + "\" is not a number");
      }
      if (!col.range.Contains(v)) {
        throw ScenarioError(where + "value " + std::string(cells[i].text) + " is out of range; allowed " +
                            col.range.Text() + col.range_note);
      }
      row[static_cast<size_t>(of_cell[i])] = v;
      at[static_cast<size_t>(of_cell[i])] = cells[i].column;
    }
    out.rows.push_back(std::move(row));
    out.lines.push_back(line_no);
    out.value_columns.push_back(std::move(at));
  }
  if (!have_header) {
    throw ScenarioError(file + ": no header line (expected a line " + CsvHeaderText(columns) +
                        ", then one row per line)");
  }
  return out;
}

}  // namespace fasp::sim
