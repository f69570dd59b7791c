// Comparing a run with a baseline run (see baseline_compare_internal.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <utility>

#include "reports/baseline_compare_internal.h"
#include "reports/html_escape.h"
#include "reports/text_format_internal.h"

namespace fasp::reports::internal {
namespace {

namespace fs = std::filesystem;

std::string ZText(double z) {
  if (std::isinf(z)) return z > 0 ? "+∞" : "−∞";
  return Signed(z, 2);
}

/// A running mean and variance (Welford), for the sample statistics of a column.
struct Accumulator {
  std::int64_t n = 0;
  double mean = 0.0, m2 = 0.0;
  void Add(double x) {
    ++n;
    const double d = x - mean;
    mean += d / static_cast<double>(n);
    m2 += d * (x - mean);
  }
  SampleStats Stats() const {
    SampleStats s;
    s.n = n;
    s.mean = mean;
    s.std = n >= 2 ? std::sqrt(m2 / static_cast<double>(n - 1)) : 0.0;
    return s;
  }
};

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  bool quoted = false;
  for (const char c : line) {
    if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted)
      out.push_back(std::exchange(cell, {}));
    else if (c != '\r')
      cell += c;
  }
  out.push_back(cell);
  return out;
}

/// A metric compared per row: the summary field, its runs.csv column, hits only or all runs.
struct Metric {
  const char* field;
  const char* label;
  const char* unit;
  int decimals;
  const char* column;
  bool hits_only;
};

const std::vector<Metric>& MetricsFor(const std::string& mode) {
  static const std::vector<Metric> aeb = {
      {"pre_braking_speed_kph_mean", "Pre-braking speed", "km/h", 2, "pre_braking_speed_kph", false},
      {"impact_speed_kph_mean", "Impact speed (hits)", "km/h", 2, "impact_speed_kph", true},
      {"friction_bound", "Friction bound", "", 3, "friction_bound", false},
      {"rms_jerk_mps3_mean", "RMS jerk", "m/s³", 3, "rms_jerk_mps3", false},
  };
  static const std::vector<Metric> acc = {
      {"pre_braking_gap_m_mean", "Pre-braking gap", "m", 2, "pre_braking_gap_m", false},
      {"relative_impact_speed_kph_mean", "Relative impact speed (hits)", "km/h", 2, "impact_speed_kph", true},
      {"friction_bound", "Friction bound", "", 3, "friction_bound", false},
      {"rms_jerk_mps3_mean", "RMS jerk", "m/s³", 3, "rms_jerk_mps3", false},
  };
  return mode == "acc" ? acc : aeb;
}

std::optional<double> SummaryNumber(const RowSummary& s, const std::string& field) {
  const nlohmann::json fields = SummaryFields(s);
  if (!fields.contains(field) || !fields.at(field).is_number()) return std::nullopt;
  return fields.at(field).get<double>();
}

std::string TableKey(const TableInput& t) {
  return t.folder.empty() ? t.name : t.folder;
}

std::map<std::string, SampleStats> SamplesOf(const ReportInputs& in, const TableInput& t, const TableRow& r) {
  const fs::path file = in.source_dir / t.folder / r.dir / "runs.csv";
  std::error_code ec;
  if (in.source_dir.empty() || !fs::is_regular_file(file, ec)) return {};
  return ReadRowSamples(file, results::ToString(r.summary.mode));
}

RowCompare CompareRow(const ReportInputs& ours, const TableInput& t, const TableRow& r,
                      const ReportInputs& base, const TableInput& bt, const TableRow& br,
                      double z_threshold) {
  RowCompare rc;
  rc.table = TableKey(t);
  rc.label = r.label;
  {
    CellCompare c;
    c.field = "hit_rate";
    c.label = "Hit rate";
    c.unit = "%";
    c.decimals = 1;
    c.scale = 100.0;
    c.ours = static_cast<double>(r.summary.hits) / static_cast<double>(r.summary.runs);
    c.base = static_cast<double>(br.summary.hits) / static_cast<double>(br.summary.runs);
    c.identical = r.summary.hits == br.summary.hits && r.summary.runs == br.summary.runs;
    c.z = TwoProportionZ(r.summary.hits, r.summary.runs, br.summary.hits, br.summary.runs);
    c.test = "two-proportion";
    c.changed = std::fabs(*c.z) > z_threshold;
    rc.cells.push_back(c);
  }
  const auto ours_samples = SamplesOf(ours, t, r);
  const auto base_samples = SamplesOf(base, bt, br);
  for (const Metric& m : MetricsFor(results::ToString(r.summary.mode))) {
    CellCompare c;
    c.field = m.field;
    c.label = m.label;
    c.unit = m.unit;
    c.decimals = m.decimals;
    c.ours = SummaryNumber(r.summary, m.field);
    c.base = SummaryNumber(br.summary, m.field);
    if (!c.ours && !c.base) {
      c.identical = true;
      c.test = "no value on either side";
      rc.cells.push_back(c);
      continue;
    }
    if (!c.ours || !c.base) {
      c.test = "a value on one side only (no hits on the other?)";
      rc.cells.push_back(c);
      continue;
    }
    c.identical = *c.ours == *c.base;
    const auto so = ours_samples.find(m.field), sb = base_samples.find(m.field);
    if (so != ours_samples.end() && sb != base_samples.end()) {
      c.z = MeanDifferenceZ(so->second, sb->second);
      c.test =
          c.z ? "difference of means"
              : "fewer than " + std::to_string(kMinSamplesForMeanTest) + " samples on a side: not tested";
    } else if (c.identical) {
      c.z = 0.0;
      c.test = "identical (no per-run data)";
    } else {
      c.test = "no per-run data (runs.csv lacks the column)";
    }
    c.changed = c.z && std::fabs(*c.z) > z_threshold;
    rc.cells.push_back(c);
  }
  (void)ours;
  return rc;
}

}  // namespace

std::map<std::string, SampleStats> ReadRowSamples(const fs::path& runs_csv, const std::string& mode) {
  std::ifstream in(runs_csv);
  if (!in) throw ReportError(runs_csv.string() + ": cannot be read");
  std::string line;
  if (!std::getline(in, line)) throw ReportError(runs_csv.string() + ":1: empty file (no header)");
  const std::vector<std::string> header = SplitCsv(line);
  auto col = [&](const std::string& name) -> int {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int hit_col = col("hit");
  struct Source {
    std::string field;
    int column;
    bool hits_only;
    Accumulator acc;
  };
  std::vector<Source> sources;
  for (const Metric& m : MetricsFor(mode)) {
    const int c = col(m.column);
    if (c >= 0 && (!m.hits_only || hit_col >= 0)) sources.push_back({m.field, c, m.hits_only, {}});
  }
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> f = SplitCsv(line);
    if (f.size() != header.size()) {
      throw ReportError(runs_csv.string() + ":" + std::to_string(line_no) + ": " + std::to_string(f.size()) +
                        " fields, the header has " + std::to_string(header.size()));
    }
    const bool hit = hit_col >= 0 && f[hit_col] == "1";
    for (Source& s : sources) {
      if (s.hits_only && !hit) continue;
      const std::string& cell = f[s.column];
      if (cell.empty() || cell == "nan" || cell == "NaN") continue;  // not applicable in this run
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || *end != '\0') {
        throw ReportError(runs_csv.string() + ":" + std::to_string(line_no) + ": column '" +
                          header[s.column] + "': '" + cell + "' is not a number");
      }
      if (std::isfinite(v)) s.acc.Add(v);
    }
  }
  std::map<std::string, SampleStats> out;
  for (const Source& s : sources) out[s.field] = s.acc.Stats();
  return out;
}

double TwoProportionZ(std::int64_t hits1, std::int64_t n1, std::int64_t hits2, std::int64_t n2) {
  if (n1 < 1 || n2 < 1 || hits1 < 0 || hits2 < 0 || hits1 > n1 || hits2 > n2) {
    throw std::invalid_argument("TwoProportionZ: need 0 <= hits <= n and n >= 1");
  }
  const double p1 = static_cast<double>(hits1) / static_cast<double>(n1);
  const double p2 = static_cast<double>(hits2) / static_cast<double>(n2);
  if (p1 == p2) return 0.0;
  const double p = static_cast<double>(hits1 + hits2) / static_cast<double>(n1 + n2);
  const double se =
      std::sqrt(p * (1.0 - p) * (1.0 / static_cast<double>(n1) + 1.0 / static_cast<double>(n2)));
  return (p1 - p2) / se;  // se > 0: p1 != p2 implies 0 < p < 1
}

std::optional<double> MeanDifferenceZ(const SampleStats& ours, const SampleStats& base) {
  if (ours.n < 1 || base.n < 1) return std::nullopt;
  if (ours.mean == base.mean) return 0.0;
  if (ours.n < kMinSamplesForMeanTest || base.n < kMinSamplesForMeanTest) return std::nullopt;
  const double se = std::sqrt(ours.std * ours.std / static_cast<double>(ours.n) +
                              base.std * base.std / static_cast<double>(base.n));
  const double d = ours.mean - base.mean;
  if (se == 0.0)
    return d > 0 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
  return d / se;
}

bool RowCompare::changed() const {
  return std::any_of(cells.begin(), cells.end(), [](const CellCompare& c) { return c.changed; });
}

Comparison CompareWithBaseline(const ReportInputs& ours, const ReportInputs& base, double z_threshold) {
  if (!(z_threshold > 0.0)) throw std::invalid_argument("CompareWithBaseline: z_threshold must be > 0");
  Comparison c;
  c.baseline_dir = base.source_dir;
  c.ours_provenance = ours.provenance;
  c.baseline_provenance = base.provenance;
  c.z_threshold = z_threshold;
  std::set<std::pair<std::string, std::string>> matched;
  std::set<std::uint64_t> ours_seeds, base_seeds;
  for (const TableInput& t : ours.tables) {
    const TableInput* bt = nullptr;
    for (const TableInput& b : base.tables) {
      if (TableKey(b) == TableKey(t)) bt = &b;
    }
    for (const TableRow& r : t.rows) {
      ours_seeds.insert(r.summary.seed);
      const TableRow* br = nullptr;
      if (bt) {
        for (const TableRow& b : bt->rows) {
          if (b.label == r.label) br = &b;
        }
      }
      if (!br) {
        RowCompare rc;
        rc.table = TableKey(t);
        rc.label = r.label;
        rc.in_base = false;
        c.rows.push_back(rc);
        ++c.ours_only;
        continue;
      }
      matched.insert({TableKey(t), r.label});
      base_seeds.insert(br->summary.seed);
      RowCompare rc = CompareRow(ours, t, r, base, *bt, *br, z_threshold);
      ++c.compared_rows;
      if (rc.changed()) ++c.changed_rows;
      for (const auto& cell : rc.cells) c.changed_cells += cell.changed ? 1 : 0;
      c.rows.push_back(std::move(rc));
    }
  }
  for (const TableInput& b : base.tables) {
    for (const TableRow& r : b.rows) {
      if (matched.count({TableKey(b), r.label})) continue;
      RowCompare rc;
      rc.table = TableKey(b);
      rc.label = r.label;
      rc.in_ours = false;
      c.rows.push_back(rc);
      ++c.baseline_only;
    }
  }
  c.seeds_differ = ours_seeds != base_seeds && !base_seeds.empty();
  return c;
}

std::string ComparisonSummaryLine(const Comparison& c) {
  std::string s = std::to_string(c.changed_rows) + (c.changed_rows == 1 ? " row" : " rows") +
                  " changed beyond MC error (|z| > " + Fixed(c.z_threshold, 1) + " in " +
                  std::to_string(c.changed_cells) + (c.changed_cells == 1 ? " cell" : " cells") + ") of " +
                  std::to_string(c.compared_rows) + " compared with the baseline";
  if (c.ours_only) s += "; " + std::to_string(c.ours_only) + " only in this run";
  if (c.baseline_only) s += "; " + std::to_string(c.baseline_only) + " only in the baseline";
  return s + ".";
}

namespace {

std::string ProvenanceText(const std::optional<Provenance>& p) {
  if (!p) return "no provenance.json";
  return "commit " + p->git_commit + ", " + p->date_utc + ", seed " + std::to_string(p->seed) + ", " +
         std::to_string(p->runs_per_row) + " runs per row";
}

}  // namespace

void RenderBaselineBanner(std::ostringstream& o, const Comparison& c) {
  const bool any = c.changed_rows > 0 || c.ours_only > 0 || c.baseline_only > 0;
  o << "<div class=\"baseline-summary " << (any ? "changed" : "same") << "\" id=\"baseline-summary\"><strong>"
    << E(ComparisonSummaryLine(c)) << "</strong> Baseline: <code>" << E(c.baseline_dir.string())
    << "</code> (" << E(ProvenanceText(c.baseline_provenance)) << "). <a href=\"#baseline\">Row by row</a>.";
  if (c.seeds_differ) {
    o << " <em>The seeds differ, so even an unchanged commit differs here within MC error.</em>";
  }
  o << "</div>\n";
}

void RenderBaselineSection(std::ostringstream& o, const Comparison& c) {
  o << "<section id=\"baseline\"><h2>Compared with the baseline</h2>\n<p>" << E(ComparisonSummaryLine(c))
    << "</p>\n<div class=\"rule\"><strong>Rule.</strong> Hit rates: two-proportion z-test, z = (p̂ − "
       "p̂<sub>b</sub>) / "
       "√(p̄(1 − p̄)(1/n + 1/n<sub>b</sub>)) with the pooled rate p̄ = (h + h<sub>b</sub>)/(n + n<sub>b</sub>). "
       "Means: "
       "difference over its standard error, z = (m − m<sub>b</sub>) / √(s²/n + "
       "s<sub>b</sub>²/n<sub>b</sub>), s the "
       "standard deviation over the row's runs (runs.csv; impact speeds over hit runs only; not tested with "
       "fewer "
       "than "
    << kMinSamplesForMeanTest
    << " samples on a side, n/a). A cell is "
       "<span class=\"badge exceeded\">changed</span> when |z| &gt; "
    << Fixed(c.z_threshold, 1)
    << " (two-sided p ≈ 0.3 %, so a report of ~100 cells flags an unchanged distribution run with other "
       "seeds less "
       "than once on average); identical values give z = 0. Same seeds pair the runs, which makes these "
       "unpaired "
       "tests conservative. This run: "
    << E(ProvenanceText(c.ours_provenance)) << ". Baseline: " << E(ProvenanceText(c.baseline_provenance))
    << ".</div>\n";
  // One table per table folder, in the order the rows appear.
  std::vector<std::string> tables;
  for (const auto& r : c.rows) {
    if (std::find(tables.begin(), tables.end(), r.table) == tables.end()) tables.push_back(r.table);
  }
  for (const std::string& table : tables) {
    const RowCompare* first = nullptr;
    for (const auto& r : c.rows) {
      if (r.table == table && !r.cells.empty() && !first) first = &r;
    }
    o << "<h3>" << E(table)
      << "</h3>\n<div class=\"scroll\"><table class=\"baseline\">\n<thead><tr>"
         "<th class=\"l\" rowspan=\"2\">Row</th><th class=\"l\" rowspan=\"2\">Change</th>";
    if (first) {
      for (const auto& cell : first->cells) {
        o << "<th class=\"grp\" colspan=\"4\">" << E(cell.label)
          << (cell.unit.empty() ? "" : " [" + E(cell.unit) + "]") << "</th>";
      }
    }
    o << "</tr>\n<tr>";
    if (first) {
      for (std::size_t k = 0; k < first->cells.size(); ++k) {
        o << "<th class=\"first\">ours</th><th>baseline</th><th>Δ</th><th>z</th>";
      }
    }
    o << "</tr></thead>\n<tbody>\n";
    for (const auto& r : c.rows) {
      if (r.table != table) continue;
      if (!r.in_ours || !r.in_base) {
        o << "<tr class=\"unmatched\"><td class=\"l label\">" << E(r.label) << "</td><td class=\"l\">"
          << (r.in_ours ? "only in this run" : "only in the baseline") << "</td>";
        if (first) o << "<td colspan=\"" << 4 * first->cells.size() << "\">—</td>";
        o << "</tr>\n";
        continue;
      }
      const bool changed = r.changed();
      o << "<tr" << (changed ? " class=\"changed\"" : "") << "><td class=\"l label\">" << E(r.label)
        << "</td><td class=\"l\">"
        << (changed ? "<span class=\"badge exceeded\">changed</span>"
                    : "<span class=\"badge met\">no change</span>")
        << "</td>";
      for (const auto& cell : r.cells) {
        auto val = [&](const std::optional<double>& v) {
          return v ? Fixed(*v * cell.scale, cell.decimals) : "—";
        };
        const std::string cls = cell.changed ? " changed" : "";
        o << "<td class=\"first" << cls << "\">" << val(cell.ours) << "</td><td class=\"paper" << cls << "\">"
          << val(cell.base) << "</td><td class=\"diff" << cls << "\">";
        if (cell.ours && cell.base)
          o << Signed((*cell.ours - *cell.base) * cell.scale, cell.decimals);
        else
          o << "—";
        o << "</td><td class=\"z" << cls << "\" title=\"" << E(cell.test) << "\">"
          << (cell.z ? E(ZText(*cell.z)) : "n/a") << "</td>";
      }
      o << "</tr>\n";
    }
    o << "</tbody></table></div>\n";
  }
  o << "</section>\n";
}

}  // namespace fasp::reports::internal
