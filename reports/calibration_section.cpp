// "Calibration across roads". See calibration_section_internal.h.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/calibration_section_internal.h"
#include "reports/html_escape.h"
#include "reports/text_format_internal.h"
#include "reports/wilson.h"
#include "results/run_record.h"

namespace fasp::reports::internal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string PercentText(double p, int decimals = 1) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f %%", decimals, 100.0 * p);
  return buf;
}

std::string Num(double v, int decimals) {
  if (!std::isfinite(v)) return "–";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// calibration.json of a folder, or a discarded value.
json ReadJson(const fs::path& file) {
  std::ifstream f(file);
  if (!f) return json(json::value_t::discarded);
  return json::parse(f, nullptr, false);
}

bool ValidRows(const json& j) {
  if (j.is_discarded() || !j.is_object() || !j.contains("rows") || !j["rows"].is_array()) return false;
  for (const json& r : j["rows"]) {
    for (const char* k :
         {"road", "label", "mode", "risk", "runs", "hits", "hit_rate", "holds", "braking_model"}) {
      if (!r.contains(k)) return false;
    }
  }
  return true;
}

std::string Key(const json& r) {
  return r["road"].get<std::string>() + "\x1f" + r["label"].get<std::string>();
}

std::string Cell(const json& r) {
  const bool holds = r.value("holds", false);
  const bool conservative = r.value("too_conservative", false);
  const char* badge = holds ? (conservative ? "conservative" : "met") : "exceeded";
  const char* word = holds ? (conservative ? "conservative" : "holds") : "above risk";
  std::string s = "<td>" + PercentText(r.value("hit_rate", 0.0)) + " <span class=\"badge " + badge + "\">" +
                  word + "</span><br><span class=\"muted\">" +
                  PercentText(r["hit_rate_ci95"].at(0).get<double>()) + "–" +
                  PercentText(r["hit_rate_ci95"].at(1).get<double>()) + "</span></td>";
  s += "<td>" + std::to_string(r.value("hits_friction", 0)) + " / " +
       std::to_string(r.value("hits_controller", 0)) + "</td>";
  s += "<td>" + (r["pre_braking"].is_number() ? Num(r["pre_braking"].get<double>(), 1) : std::string("–")) +
       "</td>";
  return s;
}

// The hit of every run of one row, by run index, from its runs.csv (found through the road
// folder's table.json); empty when the files are missing or do not match the row.
std::vector<int> RowHits(const fs::path& suite_dir, const json& row) {
  const fs::path road = suite_dir / row["road"].get<std::string>();
  const json table = ReadJson(road / "table.json");
  if (table.is_discarded() || !table.contains("rows") || !table["rows"].is_array()) return {};
  for (const json& r : table["rows"]) {
    if (!r.is_object() || r.value("label", "") != row["label"].get<std::string>() || !r.contains("dir") ||
        !r["dir"].is_string())
      continue;
    try {
      const std::vector<results::RunRecord> runs =
          results::ReadRunsCsv(road / r["dir"].get<std::string>() / "runs.csv");
      const long n = row.value("runs", 0L);
      if (static_cast<long>(runs.size()) != n) return {};
      std::vector<int> hits(runs.size(), -1);
      for (const results::RunRecord& rec : runs) {
        if (rec.run_index < 0 || rec.run_index >= n || hits[rec.run_index] != -1) return {};
        hits[rec.run_index] = rec.metrics.hit ? 1 : 0;
      }
      return hits;
    } catch (const std::exception&) {
      return {};
    }
  }
  return {};
}

// The pooled table (PoolCalibration) with the paragraph that explains it.
void RenderPooled(std::ostringstream& o, const json& rows, const fs::path& suite_dir) {
  const std::vector<CalibrationPool> pools = PoolCalibration(rows, suite_dir);
  if (pools.empty()) return;
  o << "<p>Pooled over the roads of a mode: the hits of every road at one risk over all their runs. The "
       "roads "
       "share the base seed (run k draws the same normal variates on every road), so their hits are "
       "correlated; "
       "the design effect, measured from the per-run hits (the hits of run index k summed over the roads are "
       "independent over k), widens the Wilson 95 % interval (at N / deff) and the tolerance "
       "(α + 3·√(deff·α(1−α)/N)). A pool resolves a miscalibration common to the roads, not one road's: one "
       "road at 2α moves a pool of 17 roads by α/17.</p>\n<div class=\"scroll\"><table class=\"data\"><thead>"
       "<tr><th>mode</th><th>risk</th><th>roads</th><th>runs</th><th>hits</th><th>design effect</th>"
       "<th>pooled hit rate (95 % CI)</th><th>tolerance</th></tr></thead><tbody>\n";
  for (const CalibrationPool& p : pools) {
    const std::string deff_text = p.deff_measured ? Num(p.deff, 2) : std::string("–");
    o << "<tr><td>" << E(p.mode) << "</td><td>" << PercentText(p.risk, 0) << "</td><td>" << p.roads
      << "</td><td>" << p.runs << "</td><td>" << p.hits << "</td><td>" << deff_text
      << (p.paired ? "" : " <span class=\"muted\">(runs.csv not found: independence assumed)</span>")
      << "</td><td>" << PercentText(p.rate, 2) << " <span class=\"badge " << (p.holds ? "met" : "exceeded")
      << "\">" << (p.holds ? "holds" : "above risk") << "</span><br><span class=\"muted\">"
      << PercentText(p.ci.lo, 2) << "–" << PercentText(p.ci.hi, 2) << "</span></td><td>"
      << PercentText(p.tolerance, 2) << "</td></tr>\n";
  }
  o << "</tbody></table></div>\n";
}

}  // namespace

void RenderCalibrationSection(std::ostringstream& o, const ReportInputs& in) {
  o << "<section id=\"calibration\"><h2>Calibration across roads</h2>\n";
  const json ours = ReadJson(in.source_dir / "calibration" / "calibration.json");
  if (ours.is_discarded() && !fs::exists(in.source_dir / "calibration" / "calibration.json")) {
    o << "<p class=\"muted\">No calibration suite in this run (no calibration/calibration.json; "
         "<code>fasp calibrate</code> and <code>fasp paper</code> write it).</p></section>\n";
    return;
  }
  if (!ValidRows(ours)) {
    o << "<p class=\"warn\">calibration/calibration.json is corrupt and was skipped.</p></section>\n";
    return;
  }
  const json paper = ReadJson(in.source_dir / "calibration_paper" / "calibration.json");
  const bool with_paper = ValidRows(paper);
  std::map<std::string, const json*> paper_rows;
  if (with_paper) {
    for (const json& r : paper["rows"]) paper_rows[Key(r)] = &r;
  }
  const json& rows = ours["rows"];
  long holding = 0, total = 0, friction = 0, controller = 0, hits = 0;
  std::string model;
  for (const json& r : rows) {
    ++total;
    holding += r.value("holds", false) ? 1 : 0;
    friction += r.value("hits_friction", 0L);
    controller += r.value("hits_controller", 0L);
    hits += r.value("hits", 0L);
    model = r["braking_model"].get<std::string>();
  }
  const long runs = rows.empty() ? 0 : rows[0].value("runs", 0L);
  o << "<p>The product's promise is that the hit rate does not exceed the prescribed risk on <em>any</em> "
       "road, "
       "not only on the paper's. Each road of the suite (<code>assets/calibration/</code>; any scenario file "
       "added "
       "there joins it) is run at each risk it sweeps with "
    << runs
    << " runs. A row <span class=\"badge met\">holds</span> when its hit rate is at most α + 3σ_MC, "
       "σ_MC = √(α(1−α)/N); a uniform road below 0.3 α − 3σ_MC is marked <span class=\"badge "
       "conservative\">conservative</span>. "
       "Hits are attributed: a <em>friction</em> hit had true friction work over the braking segment below "
       "the "
       "planner's α-quantile (the risk the user accepted), a <em>controller</em> hit did not (the "
       "controller's own "
       "shortfall).</p>\n";
  o << "<p><span class=\"badge " << (holding == total ? "met" : "exceeded") << "\">" << holding << " of "
    << total << " rows hold</span> with braking model <code>" << E(model) << "</code>; " << hits
    << " hits: " << friction << " friction, " << controller << " controller.";
  if (with_paper) {
    long p_hold = 0, p_total = 0;
    for (const json& r : paper["rows"]) {
      ++p_total;
      p_hold += r.value("holds", false) ? 1 : 0;
    }
    o << " The paper's literal scheme (<code>braking_model = \"paper\"</code>) on the same roads: " << p_hold
      << " of " << p_total << " hold.";
  }
  o << "</p>\n";
  RenderPooled(o, rows, in.source_dir / "calibration");
  const json timing = ReadJson(in.source_dir / "calibration" / "calibration_timing.json");
  if (!timing.is_discarded() && timing.contains("wall_time_s") && timing["wall_time_s"].is_number()) {
    o << "<p class=\"muted\">Suite wall time " << Num(timing["wall_time_s"].get<double>(), 1)
      << " s (reported apart from the tables').</p>\n";
  }
  if (fs::exists(in.source_dir / "calibration" / "calibration.png")) {
    o << "<div class=\"figs\"><figure><a href=\"calibration/calibration.png\"><img "
         "src=\"calibration/calibration.png\" "
         "alt=\"hit rate against prescribed risk for every road\"></a><figcaption><span class=\"t\">Hit rate "
         "against "
         "prescribed risk</span> One marker per road and risk (roads spread sideways), Wilson 95 % "
         "intervals, the "
         "identity line and the α + 3σ_MC tolerance; red markers break the "
         "promise.</figcaption></figure></div>\n";
  }
  o << "<div class=\"scroll\"><table class=\"data\"><thead><tr><th>road</th><th>risk</th><th>hit rate (95 % "
       "CI)</th>"
       "<th>hits friction / controller</th><th>pre-braking [km/h | m]</th>";
  if (with_paper) o << "<th>paper scheme: hit rate</th><th>friction / controller</th><th>pre-braking</th>";
  o << "</tr></thead><tbody>\n";
  for (const json& r : rows) {
    o << "<tr><td>" << E(r["road"].get<std::string>()) << " <span class=\"muted\">("
      << E(r["mode"].get<std::string>()) << (r.value("spatially_uniform", false) ? ", uniform" : "")
      << ")</span></td><td>" << PercentText(r["risk"].get<double>(), 0) << "</td>" << Cell(r);
    if (with_paper) {
      const auto it = paper_rows.find(Key(r));
      if (it != paper_rows.end()) {
        o << Cell(*it->second);
      } else {
        o << "<td colspan=\"3\" class=\"muted\">not in the paper-scheme run</td>";
      }
    }
    o << "</tr>\n";
  }
  o << "</tbody></table></div>\n<p class=\"muted\">Pre-braking: mean speed at the braking point (AEB, km/h) "
       "or mean "
       "gap when the lead starts braking (ACC, m). Per-road folders hold runs.csv with the attribution "
       "columns "
       "(braking_work_true_J_per_kg, braking_work_quantile_J_per_kg, friction_event, hit_cause). "
       "<a href=\"calibration/calibration.csv\">calibration.csv</a></p>\n</section>\n";
}

// Per mode and risk, the rows pooled: with few runs per road a row resolves only a gross
// miscalibration, the pool over the roads one common to them (the promise is per road, so
// the mean over the roads must not exceed α either). The roads share the base seed — run k
// draws the same normal variates on every road — so the hits of one run index are
// correlated across the roads; the per-index sums S_k are independent over k, and
// Var(ΣS_k) = n·Var(S_k) measures it: the design effect deff = n·Var(S_k) / (N p̂(1−p̂))
// (1 for independent roads) widens the interval (Wilson at N/deff) and the tolerance
// (α + 3·√(deff·α(1−α)/N)). deff is taken at least 1.
std::vector<CalibrationPool> PoolCalibration(const json& rows, const fs::path& suite_dir) {
  struct Pool {
    long runs = 0, hits = 0, roads = 0;
    std::vector<long> per_index;  // S_k
    bool paired = true;           // every row's runs.csv read, all of the same length
  };
  std::map<std::pair<std::string, double>, Pool> pools;  // (mode, risk)
  for (const json& r : rows) {
    Pool& p = pools[{r["mode"].get<std::string>(), r["risk"].get<double>()}];
    p.runs += r.value("runs", 0L);
    p.hits += r.value("hits", 0L);
    ++p.roads;
    if (!p.paired) continue;
    const std::vector<int> hits = RowHits(suite_dir, r);
    if (hits.empty() || (!p.per_index.empty() && p.per_index.size() != hits.size())) {
      p.paired = false;
      continue;
    }
    if (p.per_index.empty()) p.per_index.assign(hits.size(), 0);
    for (std::size_t k = 0; k < hits.size(); ++k) p.per_index[k] += hits[k];
  }
  std::vector<CalibrationPool> out;
  for (const auto& [key, p] : pools) {
    CalibrationPool c;
    c.mode = key.first;
    c.risk = key.second;
    c.roads = p.roads;
    c.runs = p.runs;
    c.hits = p.hits;
    c.paired = p.paired;
    const double alpha = key.second;
    const double n_all = static_cast<double>(std::max(1L, p.runs));
    c.rate = static_cast<double>(p.hits) / n_all;
    if (p.paired && p.per_index.size() >= 2) {
      const double n = static_cast<double>(p.per_index.size());
      double mean = 0.0, m2 = 0.0;
      for (long v : p.per_index) mean += static_cast<double>(v);
      mean /= n;
      for (long v : p.per_index) m2 += (static_cast<double>(v) - mean) * (static_cast<double>(v) - mean);
      const double var_total = n * m2 / (n - 1.0);
      const double var_independent = n_all * c.rate * (1.0 - c.rate);
      if (var_independent > 0.0) c.deff = std::max(1.0, var_total / var_independent);
      c.deff_measured = true;
    }
    const double n_eff = n_all / c.deff;
    const auto n_eff_int = std::max<std::int64_t>(1, std::llround(n_eff));
    c.ci = WilsonInterval(std::clamp<std::int64_t>(std::llround(c.rate * n_eff), 0, n_eff_int), n_eff_int);
    c.tolerance = alpha + 3.0 * std::sqrt(c.deff * alpha * (1.0 - alpha) / n_all);
    c.holds = c.rate <= c.tolerance;
    out.push_back(c);
  }
  return out;
}

json CalibrationRows(const ReportInputs& in) {
  const json ours = ReadJson(in.source_dir / "calibration" / "calibration.json");
  if (!ValidRows(ours)) return nullptr;
  return ours["rows"];
}

std::vector<std::string> CalibrationFiles(const ReportInputs& in) {
  std::vector<std::string> files;
  for (const char* dir : {"calibration", "calibration_paper"}) {
    const fs::path d = in.source_dir / dir;
    for (const char* f :
         {"calibration.json", "calibration.csv", "calibration_timing.json", "calibration.png"}) {
      if (fs::exists(d / f)) files.push_back(std::string(dir) + "/" + f);
    }
  }
  return files;
}

}  // namespace fasp::reports::internal
