// Table III and the sensitivity section of the report (see table3_internal.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "reports/html_escape.h"
#include "reports/paper_tables_internal.h"
#include "reports/table3_internal.h"
#include "reports/text_format_internal.h"

namespace fasp::reports::internal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Pp(double fraction_delta) {
  if (!std::isfinite(fraction_delta)) return "—";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.1f pp", 100.0 * fraction_delta);
  return buf;
}

std::string PctOrDash(double fraction) {
  if (!std::isfinite(fraction)) return "—";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * fraction);
  return buf;
}

const TableInput* FindTable(const ReportInputs& in, const std::string& folder) {
  for (const auto& t : in.tables) {
    if (t.folder == folder) return &t;
  }
  return nullptr;
}

bool RowMatches(const TableRow& row, const json& match) {
  for (const auto& [key, value] : match.items()) {
    const auto ours = LookupRowValue(row, key);
    if (!ours || !MatchValue(value, *ours)) return false;
  }
  return true;
}

/// The paper's hit rate [-] of the paper row matching `row` in `table`, NaN if none.
double PaperRate(const PaperTables& paper, const std::string& table, const TableRow& row) {
  const auto it = paper.tables.find(table);
  if (it == paper.tables.end()) return NAN;
  const auto idx = MatchingPaperRows(it->second, row);
  if (idx.size() != 1) return NAN;
  const json& v = it->second.rows[idx[0]].values;
  return v.contains("hit_rate") && v["hit_rate"].is_number() ? v["hit_rate"].get<double>() / 100.0 : NAN;
}

double Variance(double p, std::int64_t n) {
  return n > 0 ? p * (1.0 - p) / static_cast<double>(n) : 0.0;
}

void Finish(FactorEffect& f) {
  if (f.pairs.empty()) {
    f.verdict = "no rows";
    return;
  }
  double sum = 0.0, var = 0.0, paper_sum = 0.0;
  bool paper_all = true;
  for (const auto& p : f.pairs) {
    sum += p.to_rate - p.from_rate;
    // A pooled floor of one hit in 2n keeps z finite when both rates are 0 or 1.
    const double floor = 0.5 / static_cast<double>(std::max<std::int64_t>(1, p.from_runs + p.to_runs));
    var += Variance(std::clamp(p.from_rate, floor, 1.0 - floor), p.from_runs) +
           Variance(std::clamp(p.to_rate, floor, 1.0 - floor), p.to_runs);
    if (std::isfinite(p.paper_from) && std::isfinite(p.paper_to))
      paper_sum += p.paper_to - p.paper_from;
    else
      paper_all = false;
  }
  const double n = static_cast<double>(f.pairs.size());
  f.delta = sum / n;
  f.z = sum / std::sqrt(var);
  f.paper_delta = paper_all ? paper_sum / n : NAN;
  const int ours = f.z > 1.96 ? 1 : (f.z < -1.96 ? -1 : 0);
  if (ours == 0) {
    f.verdict = (f.delta > 0) == (f.paper_sign > 0) ? "agrees in direction, not significant"
                                                    : "opposite direction, not significant";
  } else {
    f.verdict = ours == f.paper_sign ? "agrees" : "disagrees";
  }
}

/// A figure name taken from the file must be a plain file name inside sensitivity/.
bool SafeName(const json& p) {
  if (!p.contains("figure") || !p["figure"].is_string()) return false;
  const std::string s = p["figure"].get<std::string>();
  return !s.empty() && s.find('/') == std::string::npos && s.find('\\') == std::string::npos && s != "." &&
         s != "..";
}

}  // namespace

std::vector<FactorEffect> ComputeTable3(const ReportInputs& in, const std::string& paper_tables_text,
                                        const std::string& source_name) {
  std::vector<FactorEffect> out;
  const json top = json::parse(paper_tables_text, nullptr, false);
  if (top.is_discarded() || !top.contains("table3")) return out;
  const PaperTables paper = ParsePaperTables(paper_tables_text, source_name);
  for (const json& spec : top["table3"].value("factors", json::array())) {
    FactorEffect f;
    f.factor = spec.value("factor", "");
    f.paper_effect = spec.value("paper_effect", "");
    f.paper_sign = spec.value("paper_sign", 0);
    f.paper_text = spec.value("paper_text", "");
    if (spec.contains("key")) {
      const std::string folder = spec.value("table", "");
      const std::string key = spec["key"].get<std::string>();
      const TableInput* t = FindTable(in, folder);
      if (t != nullptr) {
        for (const TableRow& a : t->rows) {
          const auto va = LookupRowValue(a, key);
          if (!va || !MatchValue(spec["from"], *va)) continue;
          for (const TableRow& b : t->rows) {
            const auto vb = LookupRowValue(b, key);
            if (!vb || !MatchValue(spec["to"], *vb)) continue;
            bool same = true;  // every other sweep key equal
            for (const std::string& k : t->sweep_keys) {
              if (k == key) continue;
              const auto x = LookupRowValue(a, k), y = LookupRowValue(b, k);
              if (!x || !y || *x != *y) same = false;
            }
            if (!same) continue;
            FactorEffect::Pair p;
            p.label = a.label + " → " + b.label;
            p.from_rate = a.summary.hit_rate;
            p.to_rate = b.summary.hit_rate;
            p.from_runs = a.summary.runs;
            p.to_runs = b.summary.runs;
            p.paper_from = PaperRate(paper, folder, a);
            p.paper_to = PaperRate(paper, folder, b);
            f.pairs.push_back(p);
          }
        }
      }
    } else if (spec.contains("from_row") && spec.contains("to_row")) {
      const json& fr = spec["from_row"];
      const json& tr = spec["to_row"];
      const TableInput* ta = FindTable(in, fr.value("table", ""));
      const TableInput* tb = FindTable(in, tr.value("table", ""));
      if (ta != nullptr && tb != nullptr) {
        for (const TableRow& a : ta->rows) {
          if (!RowMatches(a, fr["match"])) continue;
          for (const TableRow& b : tb->rows) {
            if (!RowMatches(b, tr["match"])) continue;
            FactorEffect::Pair p;
            p.label = ta->folder + " “" + a.label + "” → " + tb->folder + " “" + b.label + "”";
            p.from_rate = a.summary.hit_rate;
            p.to_rate = b.summary.hit_rate;
            p.from_runs = a.summary.runs;
            p.to_runs = b.summary.runs;
            p.paper_from = PaperRate(paper, ta->folder, a);
            p.paper_to = PaperRate(paper, tb->folder, b);
            f.pairs.push_back(p);
          }
        }
      }
    }
    Finish(f);
    out.push_back(f);
  }
  return out;
}

void RenderTable3Section(std::ostringstream& o, const ReportInputs& in, const std::string& paper_tables_text,
                         const std::string& source_name) {
  const std::vector<FactorEffect> factors = ComputeTable3(in, paper_tables_text, source_name);
  if (factors.empty()) return;
  o << "<section id=\"table3\"><h2>Table III — direction of each factor's effect on the hit rate</h2>\n"
       "<p>Each factor compares rows of our tables that differ only in that factor. Δ is the mean over the "
       "row "
       "pairs of (hit rate with − hit rate without); z is the two-proportion z score of the summed "
       "difference "
       "(|z| > 1.96: significant at 5 %). The paper's Δ is computed the same way from its Table II/IV "
       "numbers. "
       "The verdict compares the sign of our Δ with the direction Table III states.</p>\n"
       "<div class=\"scroll\"><table class=\"num\"><thead><tr><th class=\"l\">Factor</th><th "
       "class=\"l\">Paper</th>"
       "<th>Paper Δ</th><th>Our Δ</th><th>z</th><th class=\"l\">Verdict</th><th class=\"l\">Row pairs (ours, "
       "paper)"
       "</th></tr></thead><tbody>\n";
  for (const auto& f : factors) {
    // Badge colours of the report's stylesheet: met (green), exceeded (red), conservative.
    const char* cls =
        f.verdict == "agrees" ? "met" : (f.verdict == "disagrees" ? "exceeded" : "conservative");
    o << "<tr><td class=\"l label\">" << E(f.factor) << "</td><td class=\"l wrap\">" << E(f.paper_effect)
      << " — " << E(f.paper_text) << "</td><td>" << Pp(f.paper_delta) << "</td><td>" << Pp(f.delta)
      << "</td><td>";
    char z[32];
    std::snprintf(z, sizeof z, "%.1f", f.z);
    o << (f.pairs.empty() ? "—" : z) << "</td><td class=\"l\"><span class=\"badge " << cls << "\">"
      << E(f.verdict) << "</span></td><td class=\"l wrap pairs\">";
    for (const auto& p : f.pairs) {
      o << E(p.label) << ": " << PctOrDash(p.from_rate) << " → " << PctOrDash(p.to_rate);
      if (std::isfinite(p.paper_from) && std::isfinite(p.paper_to)) {
        o << " (paper " << PctOrDash(p.paper_from) << " → " << PctOrDash(p.paper_to) << ")";
      }
      o << "<br>";
    }
    o << "</td></tr>\n";
  }
  o << "</tbody></table></div>\n</section>\n";
}

void RenderRssReadingSection(std::ostringstream& o, const ReportInputs& in) {
  const TableInput* readings = FindTable(in, "table4_rss_readings");
  const TableInput* table4 = FindTable(in, "table4");
  if (readings == nullptr && table4 == nullptr) return;
  o << "<section id=\"rss-reading\"><h2>Table IV baseline: which reading of (41)-(44)</h2>\n"
       "<p>Read literally — the PD command of (44) clipped at −m̄_lower·g with m̄_lower averaged over [s, "
       "s_lead] — "
       "the baseline hits in almost every run of the Table IV scenario. Under occlusion the ice is invisible "
       "until "
       "the lead brakes on it from the ≈32 m gap the initial conditions give; the lead then brakes at its "
       "true ice "
       "friction (≈0.2 g) while the averaged clip holds the ego near the ice lower bound (≈0.135 g), which "
       "needs "
       "≈34 m of gap beyond Δd_min; and while the ego is still on snow the average over [s, s_lead] already "
       "contains "
       "the ice, so it cannot use its snow friction to shed speed, while Δs_min, averaged over mostly snow, "
       "asks for "
       "too small a gap for a stop that happens on ice. Table IV therefore uses the reading consistent with "
       "the MPC "
       "it is compared with and with §VIII's \"(41) reduces (29)-(30) under constant friction\": the clip at "
       "the lower "
       "bound where the ego is (−m_lower(s)·g, as (36)/(40e) hold the MPC) and m̄_lower averaged over the "
       "ego's "
       "stopping stretch of (29). The unclipped PD — braking at the tyre limit, which the MPC may not — is "
       "the only "
       "reading that reproduces the paper's 0.6 %. Every reading is a row of the table below "
       "(docs/rss_baseline.md).</p>\n";
  if (readings != nullptr) {
    o << "<div class=\"scroll\"><table class=\"num\"><thead><tr><th class=\"l\">Reading</th><th>Runs</th>"
         "<th>Hit rate</th><th>95 % interval</th></tr></thead><tbody>\n";
    for (const TableRow& r : readings->rows) {
      o << "<tr><td class=\"l\">" << E(r.label) << "</td><td>" << r.summary.runs << "</td><td>"
        << PctOrDash(r.summary.hit_rate) << "</td><td>" << PctOrDash(r.summary.hit_rate_ci95.lo) << " – "
        << PctOrDash(r.summary.hit_rate_ci95.hi) << "</td></tr>\n";
    }
    o << "</tbody></table></div>\n";
  }
  o << "</section>\n";
}

namespace {

/// "+12.5 pp [+0.8, +25.4]" from {"difference", "ci95"}; "—" when absent.
std::string PpInterval(const json& d) {
  if (!d.is_object() || !d.contains("difference") || !d["difference"].is_number() || !d.contains("ci95") ||
      !d["ci95"].is_array() || d["ci95"].size() != 2 || !d["ci95"][0].is_number() ||
      !d["ci95"][1].is_number()) {
    return "—";
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "%+.1f pp [%+.1f, %+.1f]", 100.0 * d["difference"].get<double>(),
                100.0 * d["ci95"][0].get<double>(), 100.0 * d["ci95"][1].get<double>());
  return buf;
}

/// Whether {"ci95"} excludes 0: +1 above, −1 below, 0 not resolved or absent.
int Side(const json& d) {
  if (!d.is_object() || !d.contains("ci95") || !d["ci95"].is_array() || d["ci95"].size() != 2 ||
      !d["ci95"][0].is_number() || !d["ci95"][1].is_number()) {
    return 0;
  }
  if (d["ci95"][0].get<double>() > 0.0) return 1;
  if (d["ci95"][1].get<double>() < 0.0) return -1;
  return 0;
}

std::string Integer(const json& v, const char* key) {
  return v.is_object() && v.contains(key) && v[key].is_number_integer()
             ? std::to_string(v[key].get<long long>())
             : std::string("—");
}

std::string Value(const json& p, const json& v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%g", v.is_number() ? v.get<double>() : NAN);
  return std::string(buf) + " " + p.value("unit", "");
}

}  // namespace

void RenderSensitivitySection(std::ostringstream& o, const ReportInputs& in) {
  o << "<section id=\"sensitivity\"><h2>Sensitivity to parameters the paper does not give</h2>\n";
  const fs::path file = in.source_dir / "sensitivity" / "sensitivity.json";
  std::ifstream f(file);
  if (!f) {
    o << "<p class=\"muted\">No sensitivity sweep in this run (no sensitivity/sensitivity.json; "
         "<code>fasp paper</code> writes it).</p></section>\n";
    return;
  }
  const json j = json::parse(f, nullptr, false);
  if (j.is_discarded() || !j.contains("parameters") || !j["parameters"].is_array()) {
    o << "<p class=\"warn\">sensitivity/sensitivity.json is corrupt and was skipped.</p></section>\n";
    return;
  }
  o << "<p>The hit rate of the ACC scenario (" << E(j.value("base_scenario", ""))
    << ") against each parameter "
    << "the paper leaves open, with far fewer runs per point than the tables (the count is in each plot's "
       "title), "
       "Wilson 95 % intervals in (a). The dotted line marks the value the tables use, the dashed line the "
       "prescribed risk. Every point runs with the tables' seed, so run k of every point drives the same "
       "friction "
       "realisation and noise: the points are compared run by run, which removes the variation they share "
       "and "
       "resolves differences that the separate intervals of (a) cannot. Panel (b) and the tables below give "
       "each "
       "point's paired difference from its own series at the tables' value, with Tango's score interval for "
       "paired proportions (it does not collapse to a point when every pair agrees); impact speeds are "
       "compared "
       "with a paired t interval over the runs that hit at both. The text under each plot also says whether "
       "the "
       "ordering of the rows that carry the paper's conclusions (lead upper vs mean, camera 60 % vs 100 %, "
       "buffer "
       "vs none) holds at every value, from the same paired comparison; a value where the interval of that "
       "difference contains 0 is reported as not resolved.</p>\n"
       "<div class=\"figs\">\n";
  for (const json& p : j["parameters"]) {
    if (!SafeName(p)) continue;
    const std::string rel = "sensitivity/" + p.value("figure", "");
    char chosen[32];
    std::snprintf(chosen, sizeof chosen, "%g", p.value("chosen", 0.0));
    o << "<figure><a href=\"" << E(UrlPath(rel)) << "\"><img src=\"" << E(UrlPath(rel)) << "\" alt=\""
      << E(p.value("name", "")) << "\"></a><figcaption><span class=\"t\">" << E(p.value("name", ""))
      << "</span> "
      << "Used: " << chosen << " " << E(p.value("unit", "")) << " (<code>" << E(p.value("key", ""))
      << "</code>; " << E(p.value("why", "")) << "). " << E(p.value("message", ""))
      << "</figcaption></figure>\n";
  }
  o << "</div>\n";
  o << "<p>Full braking below S*_eff: with the paper's 10 m and S = 10 m the in-horizon stop of §VII-D-2 "
       "(S*_eff ≤ S) can never run, because full braking takes over first; the 2 m and 5 m points let the "
       "MPC "
       "plan the stop inside its horizon (deterministic V(ρ*) ≤ V_f at the nearest node) for the last "
       "metres.</p>\n";

  // Every point against its series at the tables' value.
  o << "<h3>Paired differences from the tables' value</h3>\n"
       "<div class=\"scroll\"><table class=\"num\"><thead><tr>"
       "<th class=\"l\">Series</th><th>Value</th><th>Runs</th><th>Hit rate</th><th>Δ hit rate vs the tables' "
       "value [95 %]</th><th title=\"runs that hit only at this point / only at the tables' "
       "value\">Discordant "
       "pairs<br>(here / there)</th><th>Δ impact speed [km/h]<br>[95 %] (pairs)</th></tr></thead><tbody>\n";
  for (const json& p : j["parameters"]) {
    if (!p.contains("series") || !p["series"].is_array()) continue;
    o << "<tr class=\"group\"><th class=\"l\" colspan=\"7\">" << E(p.value("name", "")) << " · "
      << Integer(p, "runs_per_point") << " runs per point</th></tr>\n";
    for (const json& s : p["series"]) {
      if (!s.contains("points") || !s["points"].is_array() || s.value("reference", false)) continue;
      for (const json& pt : s["points"]) {
        const json& v = pt.contains("vs_chosen") ? pt["vs_chosen"] : json();
        const bool at_chosen = pt.contains("value") && pt["value"].is_number() &&
                               pt["value"].get<double>() == p.value("chosen", kNaN);
        std::string speed = "—";
        if (v.is_object() && v.contains("impact_speed_kph") && v["impact_speed_kph"].is_object()) {
          const json& sp = v["impact_speed_kph"];
          char buf[96];
          if (sp.contains("difference") && sp["difference"].is_number() && sp.contains("ci95") &&
              sp["ci95"].is_array() && sp["ci95"].size() == 2) {
            std::snprintf(buf, sizeof buf, "%+.1f [%+.1f, %+.1f] (%s)", sp["difference"].get<double>(),
                          sp["ci95"][0].get<double>(), sp["ci95"][1].get<double>(),
                          Integer(sp, "pairs").c_str());
            speed = buf;
          }
        }
        const int side = Side(v);
        o << "<tr><td class=\"l label\">" << E(s.value("label", "")) << "</td><td>"
          << E(Value(p, pt.value("value", json()))) << (at_chosen ? " (tables)" : "") << "</td><td>"
          << Integer(pt, "runs") << "</td><td>" << PctOrDash(pt.value("hit_rate", kNaN)) << "</td><td>"
          << (at_chosen ? std::string("0 (the same runs)") : E(PpInterval(v)))
          << (side != 0 ? std::string(" <span class=\"badge conservative\">differs</span>") : std::string())
          << "</td><td>"
          << (v.is_object() ? Integer(v, "point_only") + " / " + Integer(v, "chosen_only") : "—")
          << "</td><td>" << E(speed) << "</td></tr>\n";
      }
    }
  }
  o << "</tbody></table></div>\n";

  // The ordering question, value by value.
  o << "<h3>Ordering of the rows that carry the paper's conclusions</h3>\n"
       "<div class=\"scroll\"><table class=\"num\"><thead><tr>"
       "<th class=\"l\">First − second</th><th>Value</th><th>Pairs</th><th>Δ hit rate [95 %]</th>"
       "<th title=\"runs that hit only in the first row / only in the second\">Discordant pairs<br>(first / "
       "second)"
       "</th><th class=\"l\">At this value</th></tr></thead><tbody>\n";
  std::vector<std::string> verdicts;
  for (const json& p : j["parameters"]) {
    if (!p.contains("ordering") || !p["ordering"].is_object()) continue;
    const json& ord = p["ordering"];
    verdicts.push_back(p.value("name", "") + ": " + ord.value("verdict", ""));
    if (!ord.contains("points") || !ord["points"].is_array()) continue;
    o << "<tr class=\"group\"><th class=\"l\" colspan=\"6\">" << E(p.value("name", "")) << " · "
      << Integer(p, "runs_per_point") << " runs per point</th></tr>\n";
    for (const json& x : ord["points"]) {
      const int side = Side(x);
      o << "<tr><td class=\"l label\">" << E(ord.value("first", "")) << " − " << E(ord.value("second", ""))
        << "</td><td>" << E(Value(p, x.value("value", json()))) << "</td><td>" << Integer(x, "pairs")
        << "</td><td>" << E(PpInterval(x)) << "</td><td>" << Integer(x, "first_only") << " / "
        << Integer(x, "second_only") << "</td><td class=\"l\">"
        << (side < 0   ? "below"
            : side > 0 ? "above"
                       : "<span class=\"muted\">not resolved</span>")
        << "</td></tr>\n";
    }
  }
  o << "</tbody></table></div>\n";
  if (!verdicts.empty()) {
    o << "<ul class=\"small\">\n";
    for (const std::string& v : verdicts) o << "<li>" << E(v) << "</li>\n";
    o << "</ul>\n";
  }
  o << "</section>\n";
}

std::vector<std::string> SensitivityFiles(const ReportInputs& in) {
  std::vector<std::string> files;
  const fs::path file = in.source_dir / "sensitivity" / "sensitivity.json";
  std::ifstream f(file);
  if (!f) return files;
  const json j = json::parse(f, nullptr, false);
  if (j.is_discarded() || !j.contains("parameters") || !j["parameters"].is_array()) return files;
  files.push_back("sensitivity/sensitivity.json");
  for (const json& p : j["parameters"]) {
    if (SafeName(p)) files.push_back("sensitivity/" + p["figure"].get<std::string>());
  }
  return files;
}

}  // namespace fasp::reports::internal
