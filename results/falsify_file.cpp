// search.csv and falsify.json (see falsify_file.h).
#include "results/falsify_file.h"

#include <cmath>
#include <cstdio>

#include "results/rare_event_file.h"

namespace fasp::results {
namespace {

// Shortest text that reads back to the same double; empty when not finite.
std::string ExactOrEmpty(double v) {
  if (!std::isfinite(v)) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A finite number, or null.
nlohmann::ordered_json Number(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
}

}  // namespace

std::string FalsifySearchCsv(const std::vector<std::string>& names,
                             const std::vector<FalsifyCandidateRow>& rows) {
  std::string out = "method,iteration,candidate,runs_spent,batch_seed";
  for (const std::string& n : names) out += ',' + n;
  out += ",runs,failed,hits,hit_rate,hit_over_risk,objective,robustness\n";
  for (const FalsifyCandidateRow& r : rows) {
    out += r.method + ',' + std::to_string(r.iteration) + ',' + std::to_string(r.candidate) + ',' +
           std::to_string(r.runs_spent) + ',' + std::to_string(r.batch_seed);
    for (const std::string& p : r.parameters) out += ',' + p;
    const double rate = r.runs > 0 ? static_cast<double>(r.hits) / r.runs : std::nan("");
    out += ',' + std::to_string(r.runs) + ',' + std::to_string(r.failed) + ',' + std::to_string(r.hits) +
           ',' + ExactOrEmpty(rate) + ',' + ExactOrEmpty(rate / r.risk) + ',' + ExactOrEmpty(r.objective) +
           ',' + ExactOrEmpty(r.robustness) + '\n';
  }
  return out;
}

std::string FalsifyVerdict(const ProbabilityEstimate& hit, double risk) {
  if (hit.lo > risk) return "exceeds";
  if (hit.hi <= risk) return "within";
  return "undecided";
}

nlohmann::ordered_json ToJson(const FalsifySummary& s) {
  nlohmann::ordered_json j;
  nlohmann::ordered_json space;
  space["file"] = s.space_file;
  space["name"] = s.space_name;
  space["mode"] = s.mode;
  space["parameters"] = s.space_parameters;
  j["space"] = std::move(space);
  nlohmann::ordered_json search;
  search["seed"] = s.seed;
  search["budget_runs"] = s.budget_runs;
  search["runs_per_candidate"] = s.runs_per_candidate;
  search["population"] = s.population;
  search["elite_fraction"] = s.elite_fraction;
  search["smoothing"] = s.smoothing;
  search["objective"] =
      "(hits + alpha) / ((runs + 1) alpha): the posterior mean of the hit rate under a Beta(alpha, 1 - "
      "alpha) prior, "
      "over alpha";
  search["tie_break"] =
      "robustness q_alpha(margin_J_per_kg) / (0.5 V_0^2), the ceil(alpha n)-th smallest margin of the "
      "candidate's n "
      "runs (<= 0 exactly when at least ceil(alpha n) of them hit); smaller first";
  j["search"] = std::move(search);
  nlohmann::ordered_json searches = nlohmann::ordered_json::array();
  for (const FalsifySearchSummary& m : s.searches) {
    nlohmann::ordered_json o;
    o["method"] = m.method;
    o["candidates"] = m.candidates;
    o["iterations"] = m.iterations;
    o["runs"] = m.runs;
    o["best_candidate"] = m.best_candidate;
    o["best_objective"] = Number(m.best_objective);
    o["runs_to_best"] = m.runs_to_best;
    o["exceedances"] = m.exceedances;
    o["runs_to_first_exceedance"] = m.runs_to_first_exceedance
                                        ? nlohmann::ordered_json(*m.runs_to_first_exceedance)
                                        : nlohmann::ordered_json();
    searches.push_back(std::move(o));
  }
  j["searches"] = std::move(searches);
  j["verify_runs"] = s.verify_runs;
  nlohmann::ordered_json worst = nlohmann::ordered_json::array();
  for (const FalsifyWorstRoad& w : s.worst) {
    nlohmann::ordered_json o;
    o["rank"] = w.rank;
    o["file"] = w.file;
    o["description"] = w.description;
    o["method"] = w.method;
    o["candidate"] = w.candidate;
    nlohmann::ordered_json params;
    for (const auto& [k, v] : w.parameters) params[k] = v;
    o["parameters"] = std::move(params);
    o["search"] = {{"runs", w.runs},
                   {"hits", w.hits},
                   {"objective", Number(w.objective)},
                   {"robustness", Number(w.robustness)}};
    nlohmann::ordered_json v;
    v["method"] = w.verified.method;
    v["runs"] = w.verified.runs;
    v["seed"] = w.verified.seed;
    v["risk"] = w.verified.risk;
    v["hit_rate"] = w.verified.hit.p;
    v["ci95"] = {w.verified.hit.lo, w.verified.hit.hi};
    v["hit_over_risk"] = w.verified.hit.p / w.verified.risk;
    v["verdict"] = w.verified.verdict;
    v["estimate"] = ToJson(w.verified.hit);
    o["verified"] = std::move(v);
    worst.push_back(std::move(o));
  }
  j["worst"] = std::move(worst);
  return j;
}

}  // namespace fasp::results
