// What `fasp falsify` writes: search.csv (every candidate of every search: its parameters,
// runs, hits and objective) and falsify.json (the space, the search settings, one summary per
// search method, and the worst roads with their verified hit rates). No timings: the files
// are byte-identical for the same seed whatever --jobs.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "results/statistics.h"

namespace fasp::results {

struct FalsifyCandidateRow {
  std::string method;  // "ce", "random"
  int iteration = 0, candidate = 0;
  /// Search runs spent up to and including this candidate.
  long long runs_spent = 0;
  std::uint64_t batch_seed = 0;
  /// The parameter values, in the order of the header's parameter names.
  std::vector<std::string> parameters;
  int runs = 0, failed = 0, hits = 0;
  double risk = 0.0;
  /// (h + α)/((n + 1) α) and q_α(margin) / (½ V_0²) (sim/studies/falsify.h; non-finite: written empty).
  double objective = 0.0, robustness = 0.0;
};

/// search.csv: method, iteration, candidate, runs_spent, batch_seed, the parameters (risk
/// among them), runs, failed, hits, hit_rate, hit_over_risk (h/n/α), objective, robustness.
std::string FalsifySearchCsv(const std::vector<std::string>& parameter_names,
                             const std::vector<FalsifyCandidateRow>& rows);

struct FalsifySearchSummary {
  std::string method;
  int candidates = 0, iterations = 0;
  long long runs = 0;
  int best_candidate = -1;
  double best_objective = 0.0;
  long long runs_to_best = 0;
  /// Candidates whose own runs hit more often than α (h > α n), and the runs spent when the
  /// first was found (none: no such candidate).
  int exceedances = 0;
  std::optional<long long> runs_to_first_exceedance;
};

struct FalsifyVerification {
  std::string method;  // "mc" or "ce-is" (fasp rare-event's)
  int runs = 0;
  std::uint64_t seed = 0;
  ProbabilityEstimate hit;
  double risk = 0.0;
  /// "exceeds" (the interval lies above α), "within" (below or at α), "undecided".
  std::string verdict;
};

struct FalsifyWorstRoad {
  int rank = 0;
  std::string file;  // relative to the output folder
  std::string method, description;
  int candidate = 0;
  std::vector<std::pair<std::string, std::string>> parameters;
  int runs = 0, hits = 0;
  double objective = 0.0, robustness = 0.0;
  FalsifyVerification verified;
};

struct FalsifySummary {
  std::string space_file, space_name, mode;
  /// The space's dimensions as JSON (name and range, scale or choices).
  nlohmann::ordered_json space_parameters;
  std::uint64_t seed = 0;
  long long budget_runs = 0;
  int runs_per_candidate = 0, population = 0;
  double elite_fraction = 0.0, smoothing = 0.0;
  int verify_runs = 0;
  std::vector<FalsifySearchSummary> searches;
  std::vector<FalsifyWorstRoad> worst;
};

nlohmann::ordered_json ToJson(const FalsifySummary& s);

/// The verdict of an estimate against α.
std::string FalsifyVerdict(const ProbabilityEstimate& hit, double risk);

}  // namespace fasp::results
