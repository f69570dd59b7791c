// The verdicts as Markdown and as JUnit XML (see ci_summary_internal.h). The Markdown is
// GitHub-flavoured (pipe tables), every text from a file escaped so that it cannot open a
// table cell, a link or HTML; the XML is written with pugixml, which escapes attribute and
// text values.
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <pugixml.hpp>

#include "reports/ci_summary_internal.h"
#include "reports/text_format_internal.h"

namespace fasp::reports::internal {
namespace {

using nlohmann::json;

std::string Pct(double fraction, int decimals = 1) {
  return Fixed(100.0 * fraction, decimals) + " %";
}

std::string RiskText(double risk) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g %%", 100.0 * risk);
  return b;
}

/// Text from a file in a Markdown table cell: ASCII punctuation that Markdown or HTML would
/// read is backslash-escaped (GFM renders "\|" as "|"), line breaks become spaces.
std::string Md(std::string_view s) {
  std::string o;
  for (const char c : s) {
    if (c == '\n' || c == '\r') {
      o += ' ';
      continue;
    }
    if (std::string_view("\\`*_[]<>|#!~&").find(c) != std::string_view::npos) o += '\\';
    o += c;
  }
  return o;
}

std::string Mark(Verdict v) {
  switch (v) {
    case Verdict::kConservative:
      return "✅ conservative";
    case Verdict::kMet:
      return "✅ met";
    case Verdict::kExceeded:
      return "❌ **exceeded**";
  }
  return "";
}

std::string CiText(const results::Interval& ci) {
  char b[96];
  std::snprintf(b, sizeof b, "[%s, %s] %%", Fixed(100 * ci.lo, 1).c_str(), Fixed(100 * ci.hi, 1).c_str());
  return b;
}

std::string RowNumbers(const VerdictRow& r) {
  return std::to_string(r.hits) + " of " + std::to_string(r.runs) + " runs hit: hit rate " +
         Pct(static_cast<double>(r.hits) / static_cast<double>(std::max<std::int64_t>(1, r.runs))) +
         ", Wilson 95 % " + CiText(r.ci) + ", prescribed risk α_T = " + RiskText(r.risk);
}

}  // namespace

std::string VerdictMarkdown(const ReportInputs& in, const CiSummaryData& data, const Comparison* comparison,
                            const std::string& title) {
  const std::vector<VerdictRow>& rows = data.rows;
  std::ostringstream o;
  o << "## " << Md(title) << ": verdicts\n\n";
  if (in.provenance) {
    const Provenance& p = *in.provenance;
    o << "fasp " << Md(p.fasp_version) << " · commit `" << p.git_commit << "` · " << Md(p.date_utc) << " · "
      << p.runs_per_row << " runs per row · seed " << p.seed << "\n\n";
  }
  int exceeded = 0, conservative = 0;
  for (const VerdictRow& r : rows) {
    exceeded += r.verdict == Verdict::kExceeded;
    conservative += r.verdict == Verdict::kConservative;
  }
  const json& cal = data.calibration;
  long cal_hold = 0, cal_total = 0;
  if (cal.is_array()) {
    for (const json& r : cal) {
      ++cal_total;
      cal_hold += r.value("holds", false) ? 1 : 0;
    }
  }
  o << "**" << rows.size() << " rows: " << rows.size() - exceeded << " met (" << conservative
    << " of them conservative), " << exceeded << " exceeded.**";
  if (cal_total > 0) o << " **Calibration: " << cal_hold << " of " << cal_total << " road rows hold.**";
  if (comparison) o << " **Baseline: " << Md(ComparisonSummaryLine(*comparison)) << "**";
  o << "\n\n";
  o << "A row meets its prescribed risk α_T when the Wilson 95 % interval of its hit rate reaches down to "
       "α_T "
       "(conservative: the whole interval below it); it is exceeded when the interval lies above α_T.\n\n";

  o << "### Verdict: prescribed risk vs. hit rate\n\n";
  o << "| table | row | controller | α_T | hits / runs | hit rate | Wilson 95 % | verdict | paper hit rate | "
       "paper verdict |\n";
  o << "|---|---|---|---:|---:|---:|---:|---|---:|---|\n";
  for (const VerdictRow& r : rows) {
    o << "| " << Md(r.table_label) << " | " << Md(r.row) << " | " << Md(r.controller) << " | "
      << RiskText(r.risk) << " | " << r.hits << " / " << r.runs << " | "
      << Pct(static_cast<double>(r.hits) / static_cast<double>(std::max<std::int64_t>(1, r.runs))) << " | "
      << CiText(r.ci) << " | " << Mark(r.verdict) << " | " << (r.paper_rate ? Pct(*r.paper_rate) : "–")
      << " | " << (r.paper_verdict ? Mark(*r.paper_verdict) : "–") << " |\n";
  }

  if (cal.is_array() && !cal.empty()) {
    o << "\n### Calibration pool\n\n";
    o << "The calibration roads' rows pooled per mode and risk; the design effect of the shared seeds widens "
         "the "
         "interval and the tolerance α + 3·√(deff·α(1−α)/N).\n\n";
    o << "| mode | α | roads | runs | hits | design effect | pooled hit rate | 95 % CI | tolerance | verdict "
         "|\n";
    o << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
    for (const CalibrationPool& p : data.pools) {
      o << "| " << Md(p.mode) << " | " << RiskText(p.risk) << " | " << p.roads << " | " << p.runs << " | "
        << p.hits << " | " << (p.deff_measured ? Fixed(p.deff, 2) : "–") << " | " << Pct(p.rate, 2) << " | ["
        << Fixed(100 * p.ci.lo, 2) << ", " << Fixed(100 * p.ci.hi, 2) << "] % | " << Pct(p.tolerance, 2)
        << " | " << (p.holds ? "✅ holds" : "❌ **above risk**") << " |\n";
    }
  }

  if (comparison) {
    o << "\n### Changed against the baseline\n\n" << Md(ComparisonSummaryLine(*comparison)) << "\n";
    bool any = false;
    for (const RowCompare& r : comparison->rows) {
      if (!r.changed() && r.in_ours && r.in_base) continue;
      if (!any) {
        o << "\n| table | row | what | ours | baseline | z |\n|---|---|---|---:|---:|---:|\n";
        any = true;
      }
      if (!r.in_ours || !r.in_base) {
        o << "| " << Md(r.table) << " | " << Md(r.label) << " | "
          << (r.in_ours ? "only in this run" : "only in the baseline") << " | – | – | – |\n";
        continue;
      }
      for (const CellCompare& c : r.cells) {
        if (!c.changed) continue;
        auto value = [&](const std::optional<double>& v) {
          if (!v) return std::string("–");
          std::string t = Fixed(*v * c.scale, c.decimals);
          if (!c.unit.empty()) t.append(" ").append(Md(c.unit));
          return t;
        };
        const std::string z = !c.z ? "–" : std::isinf(*c.z) ? (*c.z > 0 ? "+∞" : "−∞") : Fixed(*c.z, 1);
        o << "| " << Md(r.table) << " | " << Md(r.label) << " | " << Md(c.label) << " | " << value(c.ours)
          << " | " << value(c.base) << " | " << z << " |\n";
      }
    }
  }
  return o.str();
}

std::string VerdictJunit(const CiSummaryData& data, const std::string& title) {
  const std::vector<VerdictRow>& rows = data.rows;
  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node all = doc.append_child("testsuites");
  all.append_attribute("name") = title.c_str();
  int tests_total = 0, failures_total = 0;
  double time_total = 0.0;

  struct Suite {
    pugi::xml_node node;
    int tests = 0, failures = 0;
    double time = 0.0;
  };
  auto open_suite = [&](const std::string& name) {
    Suite s;
    s.node = all.append_child("testsuite");
    s.node.append_attribute("name") = name.c_str();
    return s;
  };
  auto close_suite = [&](Suite& s) {
    s.node.append_attribute("tests") = s.tests;
    s.node.append_attribute("failures") = s.failures;
    s.node.append_attribute("errors") = 0;
    s.node.append_attribute("skipped") = 0;
    s.node.append_attribute("time") = Fixed(s.time, 3).c_str();
    tests_total += s.tests;
    failures_total += s.failures;
    time_total += s.time;
  };
  auto add_case = [](Suite& s, const std::string& classname, const std::string& name, double time,
                     bool failed, const std::string& message, const std::string& details) {
    pugi::xml_node c = s.node.append_child("testcase");
    c.append_attribute("classname") = classname.c_str();
    c.append_attribute("name") = name.c_str();
    c.append_attribute("time") = Fixed(time, 3).c_str();
    if (failed) {
      pugi::xml_node f = c.append_child("failure");
      f.append_attribute("message") = message.c_str();
      f.append_attribute("type") = "exceeded";
      f.append_child(pugi::node_pcdata).set_value(details.c_str());
    } else {
      c.append_child("system-out").append_child(pugi::node_pcdata).set_value(details.c_str());
    }
    ++s.tests;
    s.failures += failed ? 1 : 0;
    s.time += time;
  };

  // The verdict table: one suite per table, in the report's order.
  for (std::size_t i = 0; i < rows.size();) {
    Suite s = open_suite(rows[i].table_heading);
    const std::string folder = rows[i].table_folder;
    const std::string heading = rows[i].table_heading;
    for (; i < rows.size() && rows[i].table_folder == folder && rows[i].table_heading == heading; ++i) {
      const VerdictRow& r = rows[i];
      const bool failed = r.verdict == Verdict::kExceeded;
      std::string details =
          RowNumbers(r) + "; verdict " + std::string(VerdictName(r.verdict)) + "; controller " + r.controller;
      if (r.paper_rate)
        details += "; the paper's hit rate " + Pct(*r.paper_rate) + " (" +
                   std::string(VerdictName(*r.paper_verdict)) + ")";
      const std::string message =
          "hit rate " +
          Pct(static_cast<double>(r.hits) / static_cast<double>(std::max<std::int64_t>(1, r.runs))) +
          " exceeds α_T = " + RiskText(r.risk) + " (Wilson 95 % " + CiText(r.ci) + ", " +
          std::to_string(r.hits) + " of " + std::to_string(r.runs) + " runs)";
      add_case(s, "fasp." + (folder.empty() ? std::string("table") : folder), r.row, r.wall_time_s, failed,
               message, details);
    }
    close_suite(s);
  }

  // The calibration suite: one test case per road and risk, then one per pool.
  const json& cal = data.calibration;
  if (cal.is_array() && !cal.empty()) {
    Suite s = open_suite("Calibration across roads (braking model " +
                         cal.at(0)["braking_model"].get<std::string>() + ")");
    for (const json& r : cal) {
      const bool holds = r.value("holds", false);
      const double rate = r.value("hit_rate", 0.0), risk = r.value("risk", 0.0);
      const double tol = r.value("upper_tolerance", std::nan(""));
      const std::string numbers =
          std::to_string(r.value("hits", 0L)) + " of " + std::to_string(r.value("runs", 0L)) +
          " runs hit: hit rate " + Pct(rate) + ", Wilson 95 % [" +
          Fixed(100 * r["hit_rate_ci95"].at(0).get<double>(), 1) + ", " +
          Fixed(100 * r["hit_rate_ci95"].at(1).get<double>(), 1) + "] %, α = " + RiskText(risk) +
          (std::isfinite(tol) ? ", tolerance α + 3σ_MC = " + Pct(tol, 2) : std::string()) +
          "; hits friction / controller " + std::to_string(r.value("hits_friction", 0L)) + " / " +
          std::to_string(r.value("hits_controller", 0L));
      add_case(s, "fasp.calibration." + r["road"].get<std::string>(), r["label"].get<std::string>(), 0.0,
               !holds,
               "hit rate " + Pct(rate) + " above the tolerance " +
                   (std::isfinite(tol) ? Pct(tol, 2) : RiskText(risk)) + " at α = " + RiskText(risk),
               numbers);
    }
    close_suite(s);
    Suite pool = open_suite("Calibration pooled over roads");
    for (const CalibrationPool& p : data.pools) {
      const std::string numbers =
          std::to_string(p.hits) + " of " + std::to_string(p.runs) + " runs on " + std::to_string(p.roads) +
          " roads hit: pooled hit rate " + Pct(p.rate, 2) + ", 95 % [" + Fixed(100 * p.ci.lo, 2) + ", " +
          Fixed(100 * p.ci.hi, 2) + "] %, design effect " +
          (p.deff_measured ? Fixed(p.deff, 2) : "not measured") + ", tolerance " + Pct(p.tolerance, 2);
      add_case(pool, "fasp.calibration_pool." + p.mode, p.mode + " α = " + RiskText(p.risk), 0.0, !p.holds,
               "pooled hit rate " + Pct(p.rate, 2) + " above the tolerance " + Pct(p.tolerance, 2), numbers);
    }
    close_suite(pool);
  }
  all.append_attribute("tests") = tests_total;
  all.append_attribute("failures") = failures_total;
  all.append_attribute("errors") = 0;
  all.append_attribute("time") = Fixed(time_total, 3).c_str();
  std::ostringstream out;
  doc.save(out, "  ", pugi::format_default, pugi::encoding_utf8);
  return out.str();
}

}  // namespace fasp::reports::internal
