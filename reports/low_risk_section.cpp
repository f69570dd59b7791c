// "Risk at low levels" (see low_risk_section_internal.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "reports/html_escape.h"
#include "reports/low_risk_section_internal.h"
#include "results/error.h"
#include "results/rare_event_file.h"

namespace fasp::reports::internal {
namespace {

namespace fs = std::filesystem;

std::string Sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// The road folders with a table.json, sorted.
std::vector<fs::path> RoadFolders(const ReportInputs& in) {
  std::vector<fs::path> out;
  const fs::path root = in.source_dir / "rare_event";
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return out;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    if (e.is_directory() && fs::exists(e.path() / "table.json")) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// σ̂ of the estimate, from its 95 % half-width (symmetric for importance sampling; Wilson's
// mean half-width for plain Monte Carlo).
double Sigma(const results::ProbabilityEstimate& e) {
  return 0.5 * (e.hi - e.lo) / 1.959963984540054;
}

// falsify/falsify.json (`fasp falsify --out DIR/falsify`), or a discarded value.
nlohmann::json ReadFalsify(const ReportInputs& in) {
  std::ifstream f(in.source_dir / "falsify" / "falsify.json");
  if (!f) return nlohmann::json(nlohmann::json::value_t::discarded);
  const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
  if (j.is_discarded() || !j.contains("worst") || !j["worst"].is_array()) {
    return nlohmann::json(nlohmann::json::value_t::discarded);
  }
  return j;
}

// The worst roads of a search, each with its fresh verification.
void RenderWorstRoads(std::ostringstream& o, const nlohmann::json& f) {
  o << "<h3>Worst roads found by the search</h3>\n<p>From <code>fasp falsify</code> (docs/falsify.md): the "
       "roads "
       "where the search's hit rate over α was highest, each verified by a fresh, independent "
       "estimate.</p>\n";
  o << "<div class=\"scroll\"><table "
       "class=\"data\"><thead><tr><th>rank</th><th>road</th><th>α</th><th>search "
       "hits / runs</th><th>verified hit rate (95 % CI)</th><th>over "
       "α</th><th>verdict</th></tr></thead><tbody>\n";
  for (const nlohmann::json& w : f["worst"]) {
    const nlohmann::json& v = w.value("verified", nlohmann::json::object());
    const nlohmann::json& search = w.value("search", nlohmann::json::object());
    const double risk = v.value("risk", 0.0);
    const nlohmann::json ci = v.value("ci95", nlohmann::json::array({0.0, 0.0}));
    o << "<tr><td>" << w.value("rank", 0) << "</td><td class=\"wrap\"><a href=\"falsify/"
      << HtmlEscape(w.value("file", "")) << "\">" << HtmlEscape(w.value("description", "")) << "</a></td><td>"
      << Sci(risk) << "</td><td>" << search.value("hits", 0) << " / " << search.value("runs", 0)
      << "</td><td>" << Sci(v.value("hit_rate", 0.0)) << " ["
      << Sci(ci.size() == 2 ? ci[0].get<double>() : 0.0) << ", "
      << Sci(ci.size() == 2 ? ci[1].get<double>() : 0.0) << "] (" << HtmlEscape(v.value("method", "")) << ", "
      << v.value("runs", 0) << " runs)</td><td>" << Sci(v.value("hit_over_risk", 0.0)) << "</td><td>"
      << HtmlEscape(v.value("verdict", "")) << "</td></tr>\n";
  }
  o << "</tbody></table></div>\n";
}

}  // namespace

void RenderLowRiskSection(std::ostringstream& o, const ReportInputs& in) {
  o << "<section id=\"low-risk\"><h2>Risk at low levels</h2>\n";
  const std::vector<fs::path> roads = RoadFolders(in);
  const nlohmann::json falsify = ReadFalsify(in);
  if (roads.empty()) {
    o << "<p class=\"muted\">No low-risk estimates in this run (no rare_event/; <code>fasp paper</code> and "
         "<code>fasp rare-event --risk 1e-2,1e-4,1e-6 --out DIR/rare_event/ROAD</code> write them).</p>\n";
    if (!falsify.is_discarded()) RenderWorstRoads(o, falsify);
    o << "</section>\n";
    return;
  }
  o << "<p>Plain Monte Carlo cannot see a hit probability of 10⁻⁶ (±20 % would take ≈ 10⁸ runs). Here every "
       "estimate is unbiased importance sampling of the road's standard normal inputs, with the proposal "
       "fitted by "
       "the cross-entropy method (docs/rare_event.md): p̂ = (1/N) Σ w 1{hit}, its 95 % interval and its "
       "relative "
       "error (half-width / p̂). A row <span class=\"badge met\">holds</span> when p̂ ≤ α + 3σ̂ (the "
       "estimator's own "
       "standard error), like the Monte Carlo rows' α + 3σ_MC. Friction hits had the true friction work over "
       "the "
       "braking segment below the planner's α-quantile; controller hits did not.</p>\n";
  if (fs::exists(in.source_dir / "rare_event" / "low_risk.png")) {
    o << "<div class=\"figs\"><figure><a href=\"rare_event/low_risk.png\"><img "
         "src=\"rare_event/low_risk.png\" "
         "alt=\"estimated hit probability against prescribed risk, log-log\"></a><figcaption><span "
         "class=\"t\">Hit "
         "probability against prescribed risk</span> One line per road, 95 % intervals, the identity; an "
         "estimate "
         "of 0 is drawn at the floor with an open marker.</figcaption></figure></div>\n";
  }
  o << "<div class=\"scroll\"><table class=\"data\"><thead><tr><th>road</th><th>α</th><th>hit probability "
       "(95 % CI)</th><th>relative error</th><th>friction / controller hits</th><th>runs</th><th>verdict</th>"
       "</tr></thead><tbody>\n";
  int holding = 0, total = 0;
  for (const fs::path& road : roads) {
    std::vector<results::RareEventTableEntry> rows;
    try {
      rows = results::ReadRareEventTable(road / "table.json");
    } catch (const results::FileError& e) {
      o << "<tr><td colspan=\"7\" class=\"warn\">" << HtmlEscape(e.what()) << "</td></tr>\n";
      continue;
    }
    for (const auto& r : rows) {
      ++total;
      const bool holds = r.hit.p <= r.risk + 3.0 * Sigma(r.hit);
      holding += holds ? 1 : 0;
      const std::string rel = "rare_event/" + road.filename().string() + "/" + r.dir + "/rare_event.json";
      o << "<tr><td>" << HtmlEscape(r.name) << "</td><td>" << Sci(r.risk) << "</td><td>" << Sci(r.hit.p)
        << " [" << Sci(r.hit.lo) << ", " << Sci(r.hit.hi) << "]</td><td>"
        << (r.hit.relative_error ? Sci(100.0 * *r.hit.relative_error) + " %" : std::string("–"))
        << "</td><td>" << Sci(r.friction_hit.p) << " / " << Sci(r.controller_hit.p) << "</td><td><a href=\""
        << HtmlEscape(rel) << "\">" << r.runs << "</a></td><td>";
      if (!r.converged) {
        o << "<span class=\"badge conservative\">not resolved</span>";
      } else {
        o << "<span class=\"badge " << (holds ? "met\">holds" : "exceeded\">exceeds") << "</span>";
      }
      o << "</td></tr>\n";
    }
  }
  o << "</tbody></table></div>\n<p><span class=\"badge " << (holding == total ? "met" : "exceeded") << "\">"
    << holding << " of " << total << " estimates hold</span>. "
    << "Each road's folder holds table.csv and, per risk, rare_event.json (levels, proposal, interval) and "
       "runs.csv "
       "(every run's margin and importance weight).</p>\n";
  if (!falsify.is_discarded()) RenderWorstRoads(o, falsify);
  o << "</section>\n";
}

std::vector<std::string> LowRiskFiles(const ReportInputs& in) {
  std::vector<std::string> files;
  const nlohmann::json falsify = ReadFalsify(in);
  if (!falsify.is_discarded()) {
    files.push_back("falsify/falsify.json");
    for (const nlohmann::json& w : falsify["worst"]) {
      const std::string file = w.value("file", "");
      if (!file.empty() && fs::exists(in.source_dir / "falsify" / file)) files.push_back("falsify/" + file);
    }
  }
  if (fs::exists(in.source_dir / "rare_event" / "low_risk.png")) files.push_back("rare_event/low_risk.png");
  for (const fs::path& road : RoadFolders(in)) {
    const std::string base = "rare_event/" + road.filename().string() + "/";
    files.push_back(base + "table.json");
    if (fs::exists(road / "table.csv")) files.push_back(base + "table.csv");
    try {
      for (const auto& r : results::ReadRareEventTable(road / "table.json")) {
        if (fs::exists(road / r.dir / "rare_event.json")) files.push_back(base + r.dir + "/rare_event.json");
      }
    } catch (const results::FileError&) {
    }
  }
  return files;
}

}  // namespace fasp::reports::internal
