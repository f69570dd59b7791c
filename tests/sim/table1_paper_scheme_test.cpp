// The paper's literal braking scheme (controller.braking_model = "paper", set in the
// shipped paper files) still reproduces Table I as it did before the calibrated default was
// introduced. Reference: 400 runs per row, seed 1, measured on the paper scheme at the commit
// that introduced braking_model (the scheme's code path is unchanged since): hits 6, 24, 42,
// 195, 390 for risks 1, 5, 10, 50, 99 %. Tolerance: 3 standard errors of a difference of two
// independent 400-run counts (the same seeds give nearly the same counts; the tolerance
// admits solver-level changes that move individual runs).
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "sim/batch/monte_carlo.h"
#include "sim/scenario/scenario.h"

TEST_CASE("the paper scheme reproduces Table I within Monte Carlo error of its reference") {
  const auto set =
      fasp::sim::LoadScenarioFile(std::string(FASP_SOURCE_DIR) + "/assets/scenarios/table1_aeb_risk.toml");
  REQUIRE(set.combinations.size() == 5);
  const long reference_hits[] = {6, 24, 42, 195, 390};
  const int runs = 400;
  for (std::size_t k = 0; k < set.combinations.size(); ++k) {
    const fasp::sim::Scenario& s = set.combinations[k];
    CHECK(s.controller.braking_model == fasp::controller::BrakingModel::kPaper);
    fasp::sim::McOptions o;
    o.runs = runs;
    o.seed = 1;
    o.jobs = 2;
    o.progress = false;
    const fasp::sim::McResult r = fasp::sim::RunMonteCarlo(s, o, "");
    const long hits = r.summary.hits;
    const double p = std::max(reference_hits[k], 1L) / static_cast<double>(runs);
    const double tolerance = 3.0 * std::sqrt(2.0 * runs * p * (1.0 - p));
    INFO("risk " << s.controller.risk << ": " << hits << " hits, reference " << reference_hits[k] << " ± "
                 << tolerance);
    CHECK(std::fabs(static_cast<double>(hits - reference_hits[k])) <= tolerance);
  }
}
