// Assembles index.html from ReportInputs with plain string building: what was
// run, the verdict per row (Wilson 95 % interval of the hit rate vs. the prescribed risk
// α_T of eq. 32), Tables I, II and IV next to the paper's published values (§IX, §X),
// figures, frame viewers, every scenario parameter, solver timing, provenance and links to
// the raw files. Every string that comes from a file passes through HtmlEscape once.
#include "reports/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "reports/baseline_compare_internal.h"
#include "reports/calibration_section_internal.h"
#include "reports/ci_summary_internal.h"
#include "reports/html_escape.h"
#include "reports/json_file_internal.h"
#include "reports/low_risk_section_internal.h"
#include "reports/misclass_section_internal.h"
#include "reports/paper_tables_internal.h"
#include "reports/reduced_run_internal.h"
#include "reports/table3_internal.h"
#include "reports/text_format_internal.h"
#include "reports/wilson.h"
#include "results/atomic_file.h"

namespace fasp::reports {
namespace {

namespace fs = std::filesystem;
using internal::E;
using internal::Fixed;
using internal::PaperColumn;
using internal::PaperRow;
using internal::PaperTable;
using internal::PaperTables;
using internal::Signed;
using nlohmann::json;

std::string Href(std::string_view rel) {
  return HtmlEscape(UrlPath(rel));
}

std::string General(double v, int significant = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

std::string Percent(double fraction, int decimals = 1) {
  return Fixed(100.0 * fraction, decimals) + " %";
}

/// α_T as a short percentage: 0.01 → "1 %", 0.125 → "12.5 %".
std::string RiskText(double risk) {
  return General(100.0 * risk, 4) + " %";
}

/// A JSON value as display text (strings without quotes).
std::string ValueText(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_null()) return "null";
  return v.dump();
}

std::string Join(const std::string& folder, const std::string& rel) {
  return folder.empty() ? rel : folder + "/" + rel;
}

std::string Anchor(std::string_view s) {
  std::string out;
  for (const char c : s) {
    if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'))
      out += c;
    else if (c >= 'A' && c <= 'Z')
      out += static_cast<char>(c - 'A' + 'a');
    else if (!out.empty() && out.back() != '-')
      out += '-';
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? "x" : out;
}

std::string Badge(Verdict v) {
  const std::string name(VerdictName(v));
  return "<span class=\"badge " + name + "\">" + name + "</span>";
}

/// Our value of a summary field in display units, or nullopt (null / missing).
std::optional<double> OurValue(const RowSummary& s, const PaperColumn& c) {
  const json fields = SummaryFields(s);
  if (!fields.contains(c.field)) return std::nullopt;
  const json& v = fields.at(c.field);
  if (!v.is_number()) return std::nullopt;
  return v.get<double>() * c.scale;
}

std::string UnitSuffix(const std::string& unit) {
  return unit.empty() ? "" : " [" + unit + "]";
}

std::vector<PaperColumn> DefaultColumns(const TableInput& t) {
  const bool acc = !t.rows.empty() && t.rows.front().summary.mode == results::Mode::kAcc;
  std::vector<PaperColumn> cols;
  cols.push_back({"hit_rate", "Hit rate", "%", 100.0, 1, "pp"});
  if (acc) {
    cols.push_back({"pre_braking_gap_m_mean", "Pre-braking relative distance", "m", 1.0, 1, "m"});
    cols.push_back({"relative_impact_speed_kph_mean", "Relative impact speed", "km/h", 1.0, 1, "km/h"});
  } else {
    cols.push_back({"pre_braking_speed_kph_mean", "Pre-braking speed", "km/h", 1.0, 1, "km/h"});
    cols.push_back({"friction_bound", "Friction bound", "", 1.0, 2, ""});
    cols.push_back({"impact_speed_kph_mean", "Impact speed", "km/h", 1.0, 1, "km/h"});
  }
  return cols;
}

/// The paper row paired with each of our rows (or none), and the paper rows left over.
struct Pairing {
  std::vector<std::optional<std::size_t>> paper_of_row;
  std::vector<std::size_t> unmatched_paper_rows;
};

Pairing PairRows(const TableInput& t, const PaperTable* paper, std::vector<std::string>& warnings) {
  Pairing p;
  p.paper_of_row.resize(t.rows.size());
  if (!paper) return p;
  std::set<std::size_t> used;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const auto m = internal::MatchingPaperRows(*paper, t.rows[i]);
    if (m.empty()) {
      warnings.push_back(Join(t.folder, "table.json") + ": row '" + t.rows[i].label +
                         "' matches no row of the paper's " + paper->ref +
                         " (match keys of assets/paper/tables.json not found or different)");
      continue;
    }
    if (m.size() > 1) {
      warnings.push_back(Join(t.folder, "table.json") + ": row '" + t.rows[i].label + "' matches " +
                         std::to_string(m.size()) + " rows of the paper's " + paper->ref +
                         "; compared with the first, '" + paper->rows[m.front()].label + "'");
    }
    p.paper_of_row[i] = m.front();
    used.insert(m.front());
  }
  for (std::size_t k = 0; k < paper->rows.size(); ++k) {
    if (!used.count(k)) p.unmatched_paper_rows.push_back(k);
  }
  return p;
}

struct Context {
  const ReportInputs& in;
  const PaperTables& paper;
  std::vector<std::string> warnings;                // inputs' warnings plus those found while rendering
  std::map<std::string, std::string> table_anchor;  // table name and folder → anchor id
};

/// The paper table for our table: same name ("table1"), or a name that starts with it
/// followed by a non-alphanumeric character ("table4_acc_baseline", as `fasp mc` names a
/// sweep after its scenario file).
const PaperTable* PaperFor(const Context& cx, const TableInput& t) {
  const auto it = cx.paper.tables.find(t.name);
  if (it != cx.paper.tables.end()) return &it->second;
  const PaperTable* best = nullptr;
  for (const auto& [name, table] : cx.paper.tables) {
    if (t.name.size() > name.size() && t.name.rfind(name, 0) == 0 &&
        !std::isalnum(static_cast<unsigned char>(t.name[name.size()])) &&
        (!best || name.size() > best->name.size())) {
      best = &table;
    }
  }
  return best;
}

/// "Table I, §IX" → "Table I" (the part before the first comma).
std::string ShortRef(const PaperTable& p) {
  return p.ref.substr(0, p.ref.find(','));
}

/// "Table I — AEB damp asphalt, risk sweep": the paper's table name, then our title without
/// a leading copy of that name ("Table I: ..."). Plain text (escape it).
std::string TableHeading(const Context& cx, const TableInput& t) {
  const PaperTable* p = PaperFor(cx, t);
  if (!p) return t.title;
  const std::string short_ref = ShortRef(*p);
  std::string rest = t.title;
  if (rest.rfind(short_ref, 0) == 0 && rest.size() > short_ref.size() &&
      (rest[short_ref.size()] == ':' || rest[short_ref.size()] == ' ' || rest[short_ref.size()] == ',')) {
    rest.erase(0, short_ref.size());
    rest.erase(0, std::min(rest.size(), rest.find_first_not_of(":,- ")));
  }
  return rest.empty() ? short_ref : short_ref + " — " + rest;
}

/// The short name of a table in the navigation and the verdict table: the paper's reference
/// ("Table IV") for the paper table itself; for a table that only relates to it (its name
/// extends the paper table's, "table4_rss_readings") the reference and the first two words of
/// its heading, so that two tables do not share one name.
std::string TableShortLabel(const Context& cx, const TableInput& t) {
  const PaperTable* p = PaperFor(cx, t);
  if (!p) return t.name;
  const std::string short_ref = ShortRef(*p);
  if (cx.paper.tables.count(t.name) != 0) return short_ref;
  const std::string heading = TableHeading(cx, t);
  const std::string sep = " — ";
  const auto at = heading.find(sep);
  if (at == std::string::npos) return short_ref;
  std::istringstream words(heading.substr(at + sep.size()));
  std::string w, label = short_ref + " ·";
  for (int k = 0; k < 2 && words >> w; ++k) label += " " + w;
  return label;
}

// ---------------------------------------------------------------------------------------
void RenderRunSection(std::ostringstream& o, const Context& cx) {
  const auto& prov = cx.in.provenance;
  std::size_t rows = 0;
  std::int64_t runs_total = 0;
  std::set<std::string> solvers;
  for (const auto& t : cx.in.tables) {
    rows += t.rows.size();
    for (const auto& r : t.rows) {
      runs_total += r.summary.runs;
      if (!r.summary.solver.empty()) solvers.insert(r.summary.solver);
    }
  }
  std::string solver_text;
  for (const auto& s : solvers) solver_text += (solver_text.empty() ? "" : ", ") + s;
  if (prov && !prov->solver.empty()) solver_text = prov->solver;

  o << "<section id=\"run\"><h2>What was run</h2>\n<div class=\"cards\">\n";
  auto card = [&](const std::string& k, const std::string& v) {
    o << "<div class=\"card\"><div class=\"k\">" << E(k) << "</div><div class=\"v\">" << E(v)
      << "</div></div>\n";
  };
  card("Tables", std::to_string(cx.in.tables.size()));
  card("Sweep rows", std::to_string(rows));
  card("Runs in total", std::to_string(runs_total));
  if (prov) {
    card("Runs per row", std::to_string(prov->runs_per_row));
    card("Seed", std::to_string(prov->seed));
  }
  card("MPC solver", solver_text.empty() ? "—" : solver_text);
  if (prov) {
    card("Wall time", Fixed(prov->wall_time_s, 1) + " s");
    card("Machine", std::to_string(prov->cores) + " cores");
  }
  o << "</div>\n";
  if (prov && !prov->command.empty()) o << "<p>Command: <code>" << E(prov->command) << "</code></p>\n";
  o << "<ul>\n";
  for (const auto& t : cx.in.tables) {
    // Rows of one table may differ in runs (a batch taken whole from an earlier stage).
    std::int64_t lo = 0, hi = 0;
    for (const auto& r : t.rows) {
      lo = (lo == 0) ? r.summary.runs : std::min(lo, r.summary.runs);
      hi = std::max(hi, r.summary.runs);
    }
    const std::string runs = lo == hi ? std::to_string(lo) : std::to_string(lo) + "–" + std::to_string(hi);
    o << "<li><a href=\"#" << E(cx.table_anchor.at(t.folder + "/" + t.name)) << "\">"
      << E(TableHeading(cx, t)) << "</a>: " << t.rows.size() << " rows × " << runs << " runs"
      << (t.sweep_keys.empty() ? "" : ", sweep over ");
    for (std::size_t k = 0; k < t.sweep_keys.size(); ++k) {
      o << (k ? ", " : "") << "<code>" << E(t.sweep_keys[k]) << "</code>";
    }
    o << "</li>\n";
  }
  o << "<li>" << cx.in.figures.size() << " figures, " << cx.in.frames.size()
    << " frame sequences</li>\n</ul>\n";
  o << "</section>\n";
}

// ---------------------------------------------------------------------------------------
void RenderVerdictSection(std::ostringstream& o, Context& cx, const std::vector<Pairing>& pairings) {
  o << "<section id=\"verdict\"><h2>Verdict: prescribed risk vs. hit rate</h2>\n";
  o << "<div class=\"rule\"><strong>Rule.</strong> For each row, the Wilson 95 % score interval "
       "[lo, hi] of the hit rate is recomputed from the row's hits and runs "
       "(p̂ = hits/n, centre (p̂ + z²/2n)/(1 + z²/n), half-width z/(1 + z²/n)·√(p̂(1 − p̂)/n + z²/4n²), "
       "z = 1.96). The prescribed risk α_T is <span class=\"badge met\">met</span> within Monte Carlo "
       "error when lo ≤ α_T (the hit rate is not significantly above the risk); it is shown as "
       "<span class=\"badge conservative\">conservative</span> (also met) when even hi &lt; α_T "
       "(significantly below the risk), and as <span class=\"badge exceeded\">exceeded</span> when "
       "lo &gt; α_T. The paper's verdict applies the same rule to its published hit rate with n "
       "runs (hits = rate × n, rounded). Rows the paper itself expects to exceed the risk (e.g. "
       "Table II with the optimistic mean lead-friction assumption) are listed all the same.</div>\n";
  o << "<ul class=\"small\">\n";
  for (std::size_t ti = 0; ti < cx.in.tables.size(); ++ti) {
    const auto& t = cx.in.tables[ti];
    int met = 0, cons = 0, exceeded = 0;
    for (const auto& r : t.rows) {
      const Verdict v = RiskVerdict(WilsonInterval(r.summary.hits, r.summary.runs), r.summary.risk);
      if (v == Verdict::kExceeded)
        ++exceeded;
      else
        ++met;
      if (v == Verdict::kConservative) ++cons;
    }
    o << "<li><strong>" << E(TableHeading(cx, t)) << "</strong>: " << t.rows.size() << " rows — " << met
      << " met (" << cons << " of them conservative), " << exceeded << " exceeded.</li>\n";
  }
  o << "</ul>\n<div class=\"scroll\"><table class=\"verdict\">\n<thead><tr><th class=\"l\">Table</th>"
       "<th class=\"l\">Row</th><th class=\"l\">Controller</th><th>Risk α_T</th><th>Hits / runs</th>"
       "<th>Hit rate</th><th>Wilson 95 % interval</th><th class=\"l\">Verdict</th>"
       "<th class=\"first\">Paper hit rate</th><th class=\"l\">Paper verdict</th></tr></thead>\n<tbody>\n";
  for (std::size_t ti = 0; ti < cx.in.tables.size(); ++ti) {
    const auto& t = cx.in.tables[ti];
    const PaperTable* paper = PaperFor(cx, t);
    const std::string anchor = cx.table_anchor.at(t.folder + "/" + t.name);
    for (std::size_t ri = 0; ri < t.rows.size(); ++ri) {
      const auto& r = t.rows[ri];
      const Interval ci = WilsonInterval(r.summary.hits, r.summary.runs);
      o << "<tr><td class=\"l\"><a href=\"#" << E(anchor) << "\">" << E(TableShortLabel(cx, t))
        << "</a></td><td class=\"l label\">" << E(r.label) << "</td><td class=\"l\">"
        << E(results::ToString(r.summary.controller)) << "</td><td>" << E(RiskText(r.summary.risk))
        << "</td><td>" << r.summary.hits << " / " << r.summary.runs << "</td><td>"
        << Percent(static_cast<double>(r.summary.hits) / static_cast<double>(r.summary.runs)) << "</td><td>["
        << Fixed(100 * ci.lo, 1) << ", " << Fixed(100 * ci.hi, 1) << "] %</td><td class=\"l\">"
        << Badge(RiskVerdict(ci, r.summary.risk)) << "</td>";
      const auto& pk = pairings[ti].paper_of_row[ri];
      std::optional<double> paper_rate;
      if (paper && pk && paper->rows[*pk].values.contains("hit_rate") &&
          paper->rows[*pk].values.at("hit_rate").is_number()) {
        paper_rate = paper->rows[*pk].values.at("hit_rate").get<double>() / 100.0;
      }
      if (paper_rate && paper->runs > 0) {
        const auto hits =
            static_cast<std::int64_t>(std::llround(*paper_rate * static_cast<double>(paper->runs)));
        const Interval pci = WilsonInterval(std::clamp<std::int64_t>(hits, 0, paper->runs), paper->runs);
        o << "<td class=\"first\">" << Percent(*paper_rate) << "</td><td class=\"l\">"
          << Badge(RiskVerdict(pci, r.summary.risk)) << "</td>";
      } else {
        o << "<td class=\"first\">—</td><td class=\"l muted\">—</td>";
      }
      o << "</tr>\n";
    }
  }
  o << "</tbody></table></div>\n</section>\n";
}

// ---------------------------------------------------------------------------------------
void RenderChecks(std::ostringstream& o, const Context& cx) {
  o << "<section id=\"checks\"><h2>Consistency checks</h2>\n";
  if (cx.warnings.empty()) {
    o << "<p class=\"checks-ok\">All checks passed: every hit rate equals hits/runs, every engine "
         "interval equals the recomputed Wilson interval, table.json agrees with each summary.json, "
         "and every row of a table the paper publishes matched one of its rows.</p>\n";
  } else {
    o << "<div class=\"warnings\"><strong>" << cx.warnings.size()
      << (cx.warnings.size() == 1 ? " problem" : " problems") << " found in the inputs</strong><ul>\n";
    for (const auto& w : cx.warnings) o << "<li>" << E(w) << "</li>\n";
    o << "</ul></div>\n";
  }
  o << "</section>\n";
}

// ---------------------------------------------------------------------------------------
std::string FileLink(const std::string& rel, const std::string& text) {
  return "<a href=\"" + Href(rel) + "\">" + E(text) + "</a>";
}

void RenderComparison(std::ostringstream& o, const TableInput& t, const PaperTable* paper,
                      const Pairing& pairing) {
  const std::vector<PaperColumn> cols = paper ? paper->columns : DefaultColumns(t);
  const int sub = paper ? 3 : 1;
  o << "<div class=\"scroll\"><table class=\"compare\">\n<thead><tr><th class=\"l\" rowspan=\"2\">Row "
       "<span class=\"sweep\">sweep values</span></th><th rowspan=\"2\">Runs</th>";
  for (const auto& c : cols) {
    o << "<th class=\"grp\" colspan=\"" << sub << "\">" << E(c.label + UnitSuffix(c.unit)) << "</th>";
  }
  o << "</tr>\n<tr>";
  for (std::size_t k = 0; k < cols.size(); ++k) {
    if (paper)
      o << "<th class=\"first\">ours</th><th>paper</th><th>Δ</th>";
    else
      o << "<th class=\"first\">ours</th>";
  }
  o << "</tr></thead>\n<tbody>\n";
  for (std::size_t ri = 0; ri < t.rows.size(); ++ri) {
    const auto& r = t.rows[ri];
    const PaperRow* pr =
        (paper && pairing.paper_of_row[ri]) ? &paper->rows[*pairing.paper_of_row[ri]] : nullptr;
    o << "<tr><td class=\"l label\">" << E(r.label) << "<span class=\"sweep\">";
    for (std::size_t k = 0; k < t.sweep_keys.size(); ++k) {
      const std::string& key = t.sweep_keys[k];
      o << (k ? " · " : "") << E(key) << " = "
        << (r.values.contains(key) ? E(ValueText(r.values.at(key))) : "—");
    }
    o << "</span></td><td>" << r.summary.runs << "</td>";
    for (const auto& c : cols) {
      const auto ours = OurValue(r.summary, c);
      o << "<td class=\"first\">" << (ours ? Fixed(*ours, c.decimals) : "—") << "</td>";
      if (!paper) continue;
      std::optional<double> theirs;
      if (pr && pr->values.contains(c.field) && pr->values.at(c.field).is_number()) {
        theirs = pr->values.at(c.field).get<double>();
      }
      o << "<td class=\"paper\">" << (theirs ? Fixed(*theirs, c.decimals) : "—")
        << "</td><td class=\"diff\">";
      if (ours && theirs)
        o << E(Signed(*ours - *theirs, c.decimals) + (c.diff_unit.empty() ? "" : " " + c.diff_unit));
      else
        o << "—";
      o << "</td>";
    }
    o << "</tr>\n";
  }
  if (paper) {
    for (const std::size_t k : pairing.unmatched_paper_rows) {
      const PaperRow& pr = paper->rows[k];
      o << "<tr class=\"unmatched\"><td class=\"l label\">" << E(pr.label) << " (paper only)</td><td>—</td>";
      for (const auto& c : cols) {
        const bool has = pr.values.contains(c.field) && pr.values.at(c.field).is_number();
        o << "<td class=\"first\">not run</td><td class=\"paper\">"
          << (has ? Fixed(pr.values.at(c.field).get<double>(), c.decimals) : "—") << "</td><td>—</td>";
      }
      o << "</tr>\n";
    }
  }
  o << "</tbody></table></div>\n";
  if (paper) {
    o << "<p class=\"small muted\">Paper: " << E(paper->ref) << ", “" << E(paper->caption)
      << "”. Paper values are cited from the paper's text (assets/paper/tables.json); Δ = ours − paper"
         " (pp = percentage points). Means of impact speeds are over hit runs only; — means no value"
         " (no hits, or not applicable).</p>\n";
    for (const auto& n : paper->notes) o << "<p class=\"small muted\">" << E(n) << "</p>\n";
  }
}

void RenderRunStatistics(std::ostringstream& o, const TableInput& t) {
  // Two tables rather than one of twenty columns, so that each fits a laptop's window.
  o << "<h3>Run statistics</h3>\n<div class=\"scroll\"><table>\n<thead><tr>"
       "<th class=\"l\">Row</th><th class=\"l\">Scenario name</th><th class=\"l\">Mode</th><th "
       "class=\"l\">Controller</th>"
       "<th class=\"l\">Solver</th><th>Seed</th><th>RMS jerk [m/s³]</th><th>p95 |jerk| [m/s³]</th>"
       "<th>Solver failures</th><th>Fallback steps</th>"
       "<th title=\"fallback updates by reason: proven infeasible by the supervisor / solver infeasible / "
       "iteration limit / non-finite / other\">Fallback reasons (proven inf. / solver inf. / iter. limit / "
       "non-finite / other)</th><th>Failed runs</th></tr></thead>\n<tbody>\n";
  auto opt = [](const std::optional<double>& v, int d) { return v ? Fixed(*v, d) : std::string("—"); };
  // Why the supervisor fell back, and runs that threw (absent in older summaries).
  auto reasons = [](const nlohmann::json& raw) {
    const auto it = raw.find("fallback_reasons");
    if (it == raw.end() || !it->is_object()) return std::string("—");
    std::string text;
    for (const char* k :
         {"proven_infeasible", "solver_infeasible", "iteration_limit", "non_finite", "other"}) {
      if (!text.empty()) text += " / ";
      const auto v = it->find(k);
      text +=
          v != it->end() && v->is_number_integer() ? std::to_string(v->get<long long>()) : std::string("—");
    }
    return text;
  };
  auto failed_runs = [](const nlohmann::json& raw) {
    const auto it = raw.find("runs_failed");
    return it != raw.end() && it->is_number_integer() ? std::to_string(it->get<long long>())
                                                      : std::string("—");
  };
  for (const auto& r : t.rows) {
    const auto& s = r.summary;
    const json fields = SummaryFields(s);
    o << "<tr><td class=\"l label\">" << E(r.label) << "</td><td class=\"l label\">" << E(s.name)
      << "</td><td class=\"l\">" << E(results::ToString(s.mode)) << "</td><td class=\"l\">"
      << E(results::ToString(s.controller)) << "</td><td class=\"l\">" << E(s.solver) << "</td><td>" << s.seed
      << "</td><td>" << opt(s.rms_jerk_mps3_mean, 2) << "</td><td>" << opt(s.p95_jerk_mps3_mean, 2)
      << "</td><td>" << s.solver_failures << "</td><td>" << s.fallback_steps << "</td><td>" << reasons(fields)
      << "</td><td>" << failed_runs(fields) << "</td></tr>\n";
  }
  o << "</tbody></table></div>\n";
  o << "<h3>Solver and timing</h3>\n<div class=\"scroll\"><table>\n<thead><tr>"
       "<th class=\"l\">Row</th><th>Solves</th><th>Solve median [ms]</th><th>Solve p95 [ms]</th>"
       "<th>Solve max [ms]</th><th>Runs/s</th><th>Wall time [s]</th><th>Jobs</th><th>Cores</th>"
       "<th class=\"l\">Raw files</th></tr></thead>\n<tbody>\n";
  for (const auto& r : t.rows) {
    const auto& tm = r.timing;
    const std::string base = Join(t.folder, r.dir) + "/";
    o << "<tr><td class=\"l label\">" << E(r.label) << "</td><td>" << tm.solves << "</td><td>"
      << opt(tm.solve_time_ms_median, 2) << "</td><td>" << opt(tm.solve_time_ms_p95, 2) << "</td><td>"
      << opt(tm.solve_time_ms_max, 2) << "</td><td>" << General(tm.runs_per_s, 4) << "</td><td>"
      << Fixed(tm.wall_time_s, 1) << "</td><td>" << tm.jobs << "</td><td>" << tm.cores
      << "</td><td class=\"l files\">" << FileLink(base + "summary.json", "summary.json")
      << FileLink(base + "timing.json", "timing.json") << FileLink(base + "runs.csv", "runs.csv")
      << "</td></tr>\n";
  }
  o << "</tbody></table></div>\n";
}

void RenderParameters(std::ostringstream& o, const TableInput& t) {
  std::set<std::string> keys;
  for (const auto& r : t.rows) {
    for (const auto& [k, v] : r.summary.parameters.items()) {
      (void)v;
      keys.insert(k);
    }
  }
  std::vector<std::string> common, varying;
  for (const auto& k : keys) {
    bool same = true;
    for (const auto& r : t.rows) {
      if (!r.summary.parameters.contains(k) || !t.rows.front().summary.parameters.contains(k) ||
          r.summary.parameters.at(k) != t.rows.front().summary.parameters.at(k)) {
        same = false;
      }
    }
    (same ? common : varying).push_back(k);
  }
  o << "<details class=\"params\"><summary>All " << keys.size() << " scenario parameters (" << varying.size()
    << (varying.size() == 1 ? " differs" : " differ") << " between rows)</summary><div class=\"body\">\n";
  if (!varying.empty()) {
    o << "<p class=\"small\">Parameters that differ between rows:</p><div class=\"scroll\"><table><thead><tr>"
         "<th class=\"l\">Parameter</th>";
    for (const auto& r : t.rows) o << "<th>" << E(r.label) << "</th>";
    o << "</tr></thead><tbody>\n";
    for (const auto& k : varying) {
      o << "<tr><td class=\"l mono\">" << E(k) << "</td>";
      for (const auto& r : t.rows) {
        o << "<td>" << (r.summary.parameters.contains(k) ? E(ValueText(r.summary.parameters.at(k))) : "—")
          << "</td>";
      }
      o << "</tr>\n";
    }
    o << "</tbody></table></div>\n";
  }
  o << "<p class=\"small\">Parameters common to all rows:</p><div class=\"scroll\"><table><thead><tr>"
       "<th class=\"l\">Parameter</th><th class=\"l\">Value</th></tr></thead><tbody>\n";
  for (const auto& k : common) {
    o << "<tr><td class=\"l mono\">" << E(k) << "</td><td class=\"l mono\">"
      << E(ValueText(t.rows.front().summary.parameters.at(k))) << "</td></tr>\n";
  }
  o << "</tbody></table></div></div></details>\n";
  if (!t.scenario_file.empty()) {
    o << "<details class=\"scenario\"><summary>Scenario file <code>" << E(t.scenario_file)
      << "</code> as run</summary><pre class=\"toml\">" << E(t.scenario_text) << "</pre></details>\n";
  }
}

void RenderTableSection(std::ostringstream& o, const Context& cx, const TableInput& t,
                        const Pairing& pairing) {
  const PaperTable* paper = PaperFor(cx, t);
  o << "<section class=\"table\" id=\"" << E(cx.table_anchor.at(t.folder + "/" + t.name)) << "\"><h2>"
    << E(TableHeading(cx, t));
  if (paper)
    o << " <span class=\"ref\">"
      << E(paper->ref.substr(std::min(paper->ref.size(), ShortRef(*paper).size() + 2))) << "</span>";
  o << "</h2>\n";
  o << "<p class=\"files\">Files: " << FileLink(Join(t.folder, "table.json"), "table.json")
    << FileLink(Join(t.folder, "table.csv"), "table.csv");
  if (!t.scenario_file.empty()) o << FileLink(Join(t.folder, t.scenario_file), t.scenario_file);
  o << "</p>\n";
  RenderComparison(o, t, paper, pairing);
  RenderRunStatistics(o, t);
  RenderParameters(o, t);
  o << "</section>\n";
}

// ---------------------------------------------------------------------------------------
std::string SourceText(const Context& cx, const json& src) {
  if (!src.is_object() || src.empty()) return "";
  std::string out;
  auto add = [&](const std::string& s) { out += (out.empty() ? "" : ", ") + s; };
  if (src.contains("table")) {
    const std::string name = ValueText(src.at("table"));
    std::string anchor;
    for (const auto& t : cx.in.tables) {
      if (t.name == name || t.folder == name) anchor = cx.table_anchor.at(t.folder + "/" + t.name);
    }
    std::string shown = name;
    for (const auto& t : cx.in.tables) {
      if (t.name == name || t.folder == name) {
        if (const PaperTable* p = PaperFor(cx, t)) shown = ShortRef(*p);
      }
    }
    add(anchor.empty() ? E(shown) : "<a href=\"#" + E(anchor) + "\">" + E(shown) + "</a>");
  }
  if (src.contains("row")) add("row “" + E(ValueText(src.at("row"))) + "”");
  if (src.contains("seed")) add("seed " + E(ValueText(src.at("seed"))));
  if (src.contains("run_index")) add("run index " + E(ValueText(src.at("run_index"))));
  for (const auto& [k, v] : src.items()) {
    if (k == "table" || k == "row" || k == "seed" || k == "run_index") continue;
    add(E(k) + " " + E(ValueText(v)));
  }
  return out;
}

void RenderFigures(std::ostringstream& o, const Context& cx) {
  o << "<section id=\"figures\"><h2>Figures</h2>\n";
  if (cx.in.figures.empty()) {
    o << "<p class=\"muted\">No figures in this run (no figures/figures.json).</p></section>\n";
    return;
  }
  o << "<div class=\"figs\">\n";
  int n = 0;
  for (const auto& f : cx.in.figures) {
    ++n;
    const std::string rel = "figures/" + f.file;
    const std::string src = SourceText(cx, f.source);
    o << "<figure id=\"fig-" << n << "\"><a href=\"" << Href(rel) << "\"><img src=\"" << Href(rel)
      << "\" alt=\"" << E(f.title) << "\"></a><figcaption><span class=\"t\">Figure " << n << ". "
      << E(f.title) << "</span> " << E(f.caption) << "<span class=\"src\">"
      << (src.empty() ? "Source: not recorded" : "Source: " + src) << " · <code>" << E(rel)
      << "</code></span></figcaption></figure>\n";
  }
  o << "</div>\n</section>\n";
}

void RenderFrames(std::ostringstream& o, const Context& cx) {
  o << "<section id=\"frames\"><h2>Video frames</h2>\n";
  if (cx.in.frames.empty()) {
    o << "<p class=\"muted\">No frame sequences in this run (no frames/ folder).</p></section>\n";
    return;
  }
  o << "<div class=\"figs\">\n";
  int n = 0;
  for (const auto& s : cx.in.frames) {
    ++n;
    const std::string base = "frames/" + s.dir + "/";
    const std::string src = SourceText(cx, s.source);
    o << "<figure class=\"viewer\" id=\"frames-" << n << "\" data-base=\"" << Href(base) << "\" data-count=\""
      << s.count << "\" data-fps=\"" << General(s.fps, 6) << "\"><img src=\""
      << Href(base + "frame_00000.png") << "\" width=\"" << s.width << "\" height=\"" << s.height
      << "\" alt=\"" << E(s.title) << "\">"
      << "<div class=\"fv-controls\">"
         "<button type=\"button\" data-act=\"first\" aria-label=\"first frame\" disabled>«</button>"
         "<button type=\"button\" data-act=\"prev\" aria-label=\"previous frame\" disabled>‹</button>"
         "<button type=\"button\" data-act=\"play\" aria-pressed=\"false\" disabled>Play</button>"
         "<button type=\"button\" data-act=\"next\" aria-label=\"next frame\" disabled>›</button>"
         "<button type=\"button\" data-act=\"last\" aria-label=\"last frame\" disabled>»</button>"
         "<input type=\"range\" min=\"0\" max=\""
      << (s.count - 1) << "\" value=\"0\" aria-label=\"frame\" disabled><span class=\"fv-pos\">frame 1 / "
      << s.count << "</span></div>";
    if (!s.video.empty()) {
      // The H.264 video beside the frame-by-frame viewer (same frames, played by the browser).
      o << "<video class=\"fv-video\" controls preload=\"metadata\" width=\"" << s.width << "\" height=\""
        << s.height << "\" src=\"" << Href(base + s.video) << "\"><a href=\"" << Href(base + s.video) << "\">"
        << E(s.video) << "</a></video>";
    }
    o << "<figcaption><span class=\"t\">" << E(s.title) << "</span> " << E(s.caption)
      << "<span class=\"src\">" << (src.empty() ? "Source: not recorded" : "Source: " + src) << " · "
      << s.count << " frames at " << General(s.fps, 4) << " fps, " << s.width << "×" << s.height
      << " · <code>" << E(base) << "</code>"
      << (s.video.empty() ? std::string() : " · " + FileLink(base + s.video, s.video + " (H.264)"))
      << "</span></figcaption></figure>\n";
  }
  o << "</div>\n</section>\n";
}

void RenderProvenance(std::ostringstream& o, const Context& cx) {
  o << "<section id=\"provenance\"><h2>Provenance</h2>\n";
  const auto& p = cx.in.provenance;
  if (!p) {
    o << "<p class=\"muted\">No provenance.json in the input folder: version, commit and machine are "
         "unknown.</p></section>\n";
    return;
  }
  o << "<div class=\"scroll\"><table class=\"kv\"><tbody>\n";
  auto kv = [&](const std::string& k, const std::string& v) {
    o << "<tr><th class=\"l\">" << E(k) << "</th><td class=\"l wrap\">" << E(v) << "</td></tr>\n";
  };
  kv("fasp version", p->fasp_version);
  kv("Git commit", p->git_commit);
  kv("Date (UTC)", p->date_utc);
  kv("Machine",
     (p->hostname.empty() ? std::string() : p->hostname + ", ") + std::to_string(p->cores) + " cores");
  kv("Seed", std::to_string(p->seed));
  kv("Runs per row", std::to_string(p->runs_per_row));
  kv("Solver", p->solver.empty() ? "—" : p->solver);
  kv("Command", p->command.empty() ? "—" : p->command);
  kv("Wall time", Fixed(p->wall_time_s, 1) + " s");
  o << "</tbody></table></div>\n";
  o << "<h3>Stages</h3><div class=\"scroll\"><table><thead><tr><th class=\"l\">Stage</th><th>Wall time "
       "[s]</th>"
       "<th>Share of total</th><th>Runs per row</th></tr></thead><tbody>\n";
  for (const auto& s : p->stages) {
    o << "<tr><td class=\"l\">" << E(s.name) << "</td><td>" << Fixed(s.wall_time_s, 1) << "</td><td>"
      << (p->wall_time_s > 0 ? Percent(s.wall_time_s / p->wall_time_s) : std::string("—")) << "</td><td>"
      << (s.runs_per_row > 0 ? std::to_string(s.runs_per_row) : std::string("—")) << "</td></tr>\n";
  }
  o << "</tbody></table></div>\n<p class=\"files\">" << FileLink("provenance.json", "provenance.json")
    << "</p>\n";
  o << "</section>\n";
}

}  // namespace

namespace {

PaperTables LoadPaperTables(const ReportOptions& options) {
  return options.paper_tables_file.empty()
             ? internal::ParsePaperTables(internal::EmbeddedPaperTablesJson(),
                                          "assets/paper/tables.json (built in)")
             : internal::ParsePaperTables(internal::ReadTextFile(options.paper_tables_file),
                                          options.paper_tables_file.string());
}

std::optional<internal::Comparison> CompareIfAsked(const ReportInputs& inputs, const ReportOptions& options) {
  if (options.baseline_dir.empty()) return std::nullopt;
  return internal::CompareWithBaseline(inputs, ReadReportInputs(options.baseline_dir),
                                       options.baseline_z_threshold);
}

std::string ReportTitle(const ReportOptions& options) {
  return options.title.empty() ? "fasp — paper reproduction report" : options.title;
}

std::string RenderHtml(const ReportInputs& inputs, const ReportOptions& options, const PaperTables& paper,
                       const std::optional<internal::Comparison>& comparison);

}  // namespace

std::string RenderReportHtml(const ReportInputs& inputs, const ReportOptions& options) {
  return RenderHtml(inputs, options, LoadPaperTables(options), CompareIfAsked(inputs, options));
}

std::string RenderVerdictMarkdown(const ReportInputs& inputs, const ReportOptions& options) {
  const auto comparison = CompareIfAsked(inputs, options);
  return internal::VerdictMarkdown(inputs, internal::CollectCiSummaryData(inputs, LoadPaperTables(options)),
                                   comparison ? &*comparison : nullptr, ReportTitle(options));
}

std::string RenderVerdictJunit(const ReportInputs& inputs, const ReportOptions& options) {
  return internal::VerdictJunit(internal::CollectCiSummaryData(inputs, LoadPaperTables(options)),
                                ReportTitle(options));
}

internal::CiSummaryData internal::CollectCiSummaryData(const ReportInputs& inputs, const PaperTables& paper) {
  Context cx{inputs, paper, inputs.warnings, {}};
  CiSummaryData data;
  data.calibration = CalibrationRows(inputs);
  if (data.calibration.is_array())
    data.pools = PoolCalibration(data.calibration, inputs.source_dir / "calibration");
  std::vector<VerdictRow>& out = data.rows;
  for (const auto& t : inputs.tables) {
    const PaperTable* p = PaperFor(cx, t);
    const Pairing pairing = PairRows(t, p, cx.warnings);
    for (std::size_t ri = 0; ri < t.rows.size(); ++ri) {
      const auto& r = t.rows[ri];
      VerdictRow v;
      v.table_folder = t.folder;
      v.table_label = TableShortLabel(cx, t);
      v.table_heading = TableHeading(cx, t);
      v.row = r.label;
      v.controller = results::ToString(r.summary.controller);
      v.risk = r.summary.risk;
      v.hits = r.summary.hits;
      v.runs = r.summary.runs;
      v.ci = WilsonInterval(r.summary.hits, r.summary.runs);
      v.verdict = RiskVerdict(v.ci, r.summary.risk);
      v.wall_time_s = r.timing.wall_time_s;
      const auto& pk = pairing.paper_of_row[ri];
      if (p && pk && p->rows[*pk].values.contains("hit_rate") &&
          p->rows[*pk].values.at("hit_rate").is_number() && p->runs > 0) {
        v.paper_rate = p->rows[*pk].values.at("hit_rate").get<double>() / 100.0;
        const auto hits =
            static_cast<std::int64_t>(std::llround(*v.paper_rate * static_cast<double>(p->runs)));
        v.paper_verdict =
            RiskVerdict(WilsonInterval(std::clamp<std::int64_t>(hits, 0, p->runs), p->runs), v.risk);
      }
      out.push_back(std::move(v));
    }
  }
  return data;
}

namespace {

std::string RenderHtml(const ReportInputs& inputs, const ReportOptions& options, const PaperTables& paper,
                       const std::optional<internal::Comparison>& comparison) {
  Context cx{inputs, paper, inputs.warnings, {}};
  std::set<std::string> used_anchors = {
      "run",         "verdict",          "checks",   "figures", "frames",      "provenance", "img-status",
      "reduced-run", "baseline-summary", "baseline", "table3",  "sensitivity", "rss-reading"};
  for (const auto& t : inputs.tables) {
    std::string a = "tab-" + Anchor(t.folder.empty() ? t.name : t.folder);
    while (!used_anchors.insert(a).second) a += "-x";
    cx.table_anchor[t.folder + "/" + t.name] = a;
  }
  std::vector<Pairing> pairings;
  for (const auto& t : inputs.tables) pairings.push_back(PairRows(t, PaperFor(cx, t), cx.warnings));

  const std::string css = internal::EmbeddedReportCss();
  const std::string js = internal::EmbeddedReportJs();
  if (css.find("</") != std::string::npos || js.find("</") != std::string::npos) {
    throw ReportError(
        "assets/report: the stylesheet or script contains '</', which would end the inline block");
  }
  const std::string title = ReportTitle(options);

  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>"
    << E(title) << "</title>\n<style>\n"
    << css << "</style>\n</head>\n<body>\n";
  o << "<header class=\"top\"><div class=\"inner\"><h1>" << E(title)
    << "</h1>\n<p>Friction-aware speed planning "
       "with Gaussian-process friction uncertainty and chance-constrained MPC: Monte Carlo validation "
       "against the "
       "paper's Tables I, II and IV.";
  if (inputs.provenance) {
    o << " fasp " << E(inputs.provenance->fasp_version) << " · commit <code>"
      << E(inputs.provenance->git_commit) << "</code> · " << E(inputs.provenance->date_utc);
  }
  o << "</p>\n<nav class=\"toc\"><a href=\"#run\">What was run</a><a href=\"#verdict\">Verdict</a>"
       "<a href=\"#checks\">Checks</a>";
  for (const auto& t : inputs.tables) {
    o << "<a href=\"#" << E(cx.table_anchor.at(t.folder + "/" + t.name)) << "\">" << E(TableShortLabel(cx, t))
      << "</a>";
  }
  if (comparison) o << "<a href=\"#baseline\">Baseline</a>";
  o << "<a href=\"#table3\">Table III</a><a href=\"#sensitivity\">Sensitivity</a>";
  o << "<a href=\"#calibration\">Calibration</a><a href=\"#low-risk\">Low risk</a>";
  o << "<a href=\"#figures\">Figures</a><a href=\"#frames\">Frames</a><a href=\"#provenance\">Provenance</a>"
       "</nav></div></header>\n<main>\n<div id=\"img-status\" class=\"img-status\"></div>\n";
  internal::RenderReducedRunNotice(o, inputs, paper);
  if (comparison) internal::RenderBaselineBanner(o, *comparison);
  RenderRunSection(o, cx);
  RenderVerdictSection(o, cx, pairings);
  RenderChecks(o, cx);
  if (comparison) internal::RenderBaselineSection(o, *comparison);
  for (std::size_t i = 0; i < inputs.tables.size(); ++i)
    RenderTableSection(o, cx, inputs.tables[i], pairings[i]);
  // Table III from the rows, and the sensitivity to unstated parameters.
  internal::RenderTable3Section(o, inputs,
                                options.paper_tables_file.empty()
                                    ? std::string(internal::EmbeddedPaperTablesJson())
                                    : internal::ReadTextFile(options.paper_tables_file),
                                options.paper_tables_file.empty() ? "assets/paper/tables.json (built in)"
                                                                  : options.paper_tables_file.string());
  internal::RenderRssReadingSection(o, inputs);
  internal::RenderSensitivitySection(o, inputs);
  internal::RenderCalibrationSection(o, inputs);
  internal::RenderLowRiskSection(o, inputs);
  internal::RenderMisclassSection(o, inputs);
  RenderFigures(o, cx);
  RenderFrames(o, cx);
  RenderProvenance(o, cx);
  o << "<footer>Generated by <code>fasp report</code> from the files in this folder; every number above "
       "except the paper's columns was computed by the run recorded here. Paper values: "
       "assets/paper/tables.json.</footer>\n</main>\n<script>\n"
    << js << "</script>\n</body>\n</html>\n";
  return o.str();
}

/// Every file the report links, relative to in_dir.
std::vector<std::string> LinkedFiles(const ReportInputs& in) {
  std::vector<std::string> files;
  if (in.provenance) files.push_back("provenance.json");
  for (const auto& t : in.tables) {
    files.push_back(Join(t.folder, "table.json"));
    files.push_back(Join(t.folder, "table.csv"));
    if (!t.scenario_file.empty()) files.push_back(Join(t.folder, t.scenario_file));
    for (const auto& r : t.rows) {
      for (const char* f : {"summary.json", "timing.json", "runs.csv"})
        files.push_back(Join(t.folder, r.dir + "/" + f));
    }
  }
  for (const std::string& f : internal::SensitivityFiles(in)) files.push_back(f);
  for (const std::string& f : internal::CalibrationFiles(in)) files.push_back(f);
  for (const std::string& f : internal::LowRiskFiles(in)) files.push_back(f);
  for (const std::string& f : internal::MisclassFiles(in)) files.push_back(f);
  if (!in.figures.empty()) files.push_back("figures/figures.json");
  for (const auto& f : in.figures) files.push_back("figures/" + f.file);
  for (const auto& s : in.frames) {
    files.push_back("frames/" + s.dir + "/frames.json");
    if (!s.video.empty()) files.push_back("frames/" + s.dir + "/" + s.video);
    for (std::int64_t k = 0; k < s.count; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05lld.png", static_cast<long long>(k));
      files.push_back("frames/" + s.dir + "/" + name);
    }
  }
  return files;
}

}  // namespace

void BuildReport(const fs::path& in_dir, const fs::path& out_dir, const ReportOptions& options) {
  const ReportInputs inputs = ReadReportInputs(in_dir);
  // The comparison and the paper's tables once, for the page and for the CI summaries.
  const PaperTables paper = LoadPaperTables(options);
  const std::optional<internal::Comparison> comparison = CompareIfAsked(inputs, options);
  const std::string html = RenderHtml(inputs, options, paper, comparison);
  std::string markdown, junit;
  if (!options.markdown_file.empty() || !options.junit_file.empty()) {
    const internal::CiSummaryData data = internal::CollectCiSummaryData(inputs, paper);
    if (!options.markdown_file.empty()) {
      markdown =
          internal::VerdictMarkdown(inputs, data, comparison ? &*comparison : nullptr, ReportTitle(options));
    }
    if (!options.junit_file.empty()) junit = internal::VerdictJunit(data, ReportTitle(options));
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    throw ReportError(out_dir.string() + ": cannot create the output folder" +
                      (ec ? ": " + ec.message() : ""));
  }
  const bool same = fs::equivalent(in_dir, out_dir, ec);
  if (!same) {
    for (const auto& rel : LinkedFiles(inputs)) results::CopyFileAtomic(in_dir / rel, out_dir / rel);
  }
  const fs::path target = out_dir / "index.html";
  results::RemoveStaleTemporaries(target);
  results::WriteFileAtomic(target, html, options.after_partial_write);
  if (!options.markdown_file.empty()) results::WriteFileAtomic(options.markdown_file, markdown);
  if (!options.junit_file.empty()) results::WriteFileAtomic(options.junit_file, junit);
}

}  // namespace fasp::reports
