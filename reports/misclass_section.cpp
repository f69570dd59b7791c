// "When the road-surface class is wrong" (see misclass_section_internal.h).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "reports/html_escape.h"
#include "reports/misclass_section_internal.h"

namespace fasp::reports::internal {
namespace {

namespace fs = std::filesystem;

std::string F(const char* format, double v) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

double Num(const nlohmann::json& row, const char* key) {
  const auto it = row.find(key);
  return it != row.end() && it->is_number() ? it->get<double>() : std::nan("");
}

}  // namespace

void RenderMisclassSection(std::ostringstream& o, const ReportInputs& in) {
  const fs::path file = in.source_dir / "misclass" / "misclass.json";
  if (!fs::exists(file)) return;
  o << "<section id=\"misclassification\"><h2>When the road-surface class is wrong</h2>\n";
  std::ifstream f(file);
  const nlohmann::json rows = nlohmann::json::parse(f, nullptr, false);
  if (rows.is_discarded() || !rows.is_array()) {
    o << "<p class=\"warn\">misclass/misclass.json cannot be read (not a JSON array of "
         "rows).</p>\n</section>\n";
    return;
  }
  o << "<p>The paper's guarantee assumes the classifier's label right (§XI-f). With "
       "<code>[[friction.alternatives]]</code> the Monte Carlo draws each run's true class; the "
       "<code>stated</code> planner plans with the label's GP (the paper), the <code>mixture</code> planner "
       "with the "
       "mixture of the classes, its class probabilities updated from the observations when estimation is on "
       "(docs/misclassification.md). A row <span class=\"badge met\">holds</span> when its hit rate is at "
       "most "
       "α + 3σ_MC.</p>\n";
  if (fs::exists(in.source_dir / "misclass" / "class_posterior.png")) {
    o << "<div class=\"figs\"><figure><a href=\"misclass/class_posterior.png\"><img "
         "src=\"misclass/class_posterior.png\" "
         "alt=\"probability of the true class against distance\"></a><figcaption><span class=\"t\">P(true "
         "class) "
         "against distance</span> Mixture planner with estimation; one line per run, correctly classified "
         "runs "
         "solid, misclassified dashed.</figcaption></figure></div>\n";
  }
  o << "<div class=\"scroll\"><table class=\"data\"><thead><tr><th>alternatives</th><th>road</th><th>α</th>"
       "<th>planner</th><th>estimation</th><th>hit rate (95 % CI)</th><th>hits / runs</th><th>misclassified "
       "runs "
       "(hits)</th><th>pre-braking speed: correct / misclassified</th><th>verdict</th></tr></thead><tbody>\n";
  int holding[2] = {0, 0}, total[2] = {0, 0};
  for (const nlohmann::json& r : rows) {
    if (!r.is_object()) continue;
    const bool mixture = r.value("prior_model", "") == "mixture";
    const bool holds = r.value("holds_risk_3sigma", false);
    ++total[mixture];
    holding[mixture] += holds;
    o << "<tr><td>" << HtmlEscape(r.value("alternatives", "")) << "</td><td>"
      << (r.value("spatially_uniform", true) ? "uniform" : "Matérn") << "</td><td>"
      << F("%.3g %%", 100 * Num(r, "risk")) << "</td><td>" << HtmlEscape(r.value("prior_model", ""))
      << "</td><td>" << (r.value("estimation", false) ? "on" : "off") << ", "
      << F("%.0f km/h", 3.6 * Num(r, "initial_speed_mps")) << "</td><td>"
      << F("%.2f %%", 100 * Num(r, "hit_rate")) << " [" << F("%.2f", 100 * Num(r, "ci95_low")) << ", "
      << F("%.2f", 100 * Num(r, "ci95_high")) << "]</td><td>" << r.value("hits", 0) << " / "
      << r.value("runs", 0) << "</td><td>" << r.value("misclassified_runs", 0) << " ("
      << r.value("misclassified_hits", 0) << ")</td><td>"
      << F("%.1f", 3.6 * Num(r, "pre_braking_speed_correct_mps")) << " / "
      << F("%.1f km/h", 3.6 * Num(r, "pre_braking_speed_misclassified_mps"))
      << "</td><td><span class=\"badge " << (holds ? "met\">holds" : "exceeded\">exceeds")
      << "</span></td></tr>\n";
  }
  o << "</tbody></table></div>\n<p><span class=\"badge " << (holding[1] == total[1] ? "met" : "exceeded")
    << "\">" << holding[1] << " of " << total[1] << " mixture rows hold</span> <span class=\"badge "
    << (holding[0] == total[0] ? "met" : "exceeded") << "\">" << holding[0] << " of " << total[0]
    << " stated rows hold</span></p>\n</section>\n";
}

std::vector<std::string> MisclassFiles(const ReportInputs& in) {
  std::vector<std::string> files;
  for (const char* name : {"misclass.json", "misclass.md", "class_posterior.png"}) {
    if (fs::exists(in.source_dir / "misclass" / name)) files.push_back(std::string("misclass/") + name);
  }
  return files;
}

}  // namespace fasp::reports::internal
