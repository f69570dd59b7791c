// Closed-loop friction estimation: off reproduces the paper's runs byte for byte
// (with or without an [estimation] table that leaves it off), on conditions the planning
// posterior on the observations as they arrive, fleet reports with noise growing with age,
// and the risk guarantee where the prior is right (small Monte Carlo, honest tolerance).
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "sim/plant/friction_estimator.h"
#include "sim/run/closed_loop.h"
#include "sim/run/run_log_io.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/estimation_study.h"
#include "tests/support/files.h"

using fasp::testing::ReadFile;

namespace {

std::string Asset(const std::string& name) {
  return ReadFile(std::string(FASP_SOURCE_DIR) + "/assets/scenarios/" + name);
}

// Everything a run writes (log.csv, control.csv, summary.json) as one string, with the
// measured solve times (wall clock, the only part that varies between identical runs) zeroed.
std::string RunBytes(const fasp::sim::Scenario& s, int k) {
  const fasp::gp::FrictionField field(s.friction);
  fasp::sim::ClosedLoop loop(s, field);
  fasp::sim::RunLog log = loop.Run(fasp::sim::MixSeed(1, k), k, fasp::sim::RunOptions{});
  log.metrics.solve_time_s_total = 0.0;
  for (auto& c : log.controls) c.solve_time_s = 0.0;
  return fasp::sim::PlantLogCsv(log) + fasp::sim::ControlLogCsv(log) + fasp::sim::RunSummaryJson(log).dump();
}

}  // namespace

TEST_CASE("estimation off reproduces the paper's runs byte for byte") {
  for (const char* file : {"aeb_damp_asphalt.toml", "acc_snow_ice.toml"}) {
    const std::string text = Asset(file);
    const fasp::sim::Scenario plain = fasp::sim::ParseScenario(text, file).base;
    const fasp::sim::Scenario off =
        fasp::sim::ParseScenario(text +
                                     "\n[estimation]\nenabled = false\nwheel_speed_noise_radps = 0.5\n"
                                     "abs_bin_m = 3.0\n",
                                 file)
            .base;
    CHECK_FALSE(plain.estimation.enabled);
    CHECK_FALSE(off.estimation.enabled);
    CHECK(off.estimation.abs_bin_m == 3.0);
    for (int k = 0; k < 2; ++k) {
      INFO(file << " run " << k);
      const std::string a = RunBytes(plain, k);
      CHECK(a == RunBytes(off, k));
      // And the same as a scenario whose reader never saw estimation keys (the paper's).
      fasp::sim::Scenario untouched = plain;
      untouched.estimation = fasp::sim::EstimationOptions{};
      CHECK(a == RunBytes(untouched, k));
    }
  }
}

TEST_CASE("estimation on: ABS observations arrive while braking and the plan uses the posterior") {
  fasp::sim::Scenario s =
      fasp::sim::ParseScenario(Asset("aeb_damp_asphalt.toml") + "\n[estimation]\nenabled = true\n", "aeb")
          .base;
  s.controller.braking_model = fasp::controller::BrakingModel::kAbs;
  const fasp::gp::FrictionField field(s.friction);
  fasp::sim::ClosedLoop loop(s, field);
  const fasp::sim::RunLog log = loop.Run(fasp::sim::MixSeed(1, 3), 3, fasp::sim::RunOptions{});
  int abs = 0;
  for (const auto& o : log.observations) {
    abs += o.source == "abs";
    CHECK(o.noise_std > 0.0);
    CHECK(std::fabs(o.mu - log.true_friction.At(o.at_m)) < 4.0 * o.noise_std);
  }
  CHECK(abs >= 3);
  // The bound the last plans used is the posterior's: on a uniform road ABS observations
  // of μ pull m_lower to within a few noise std of the truth.
  const double truth = log.true_friction.At(60.0);
  const auto bands = fasp::sim::PosteriorSnapshots(s, log, 2, 0.0, 100.0);
  REQUIRE(bands.size() == 2);
  const double prior_width = bands[0].prior_upper[100] - bands[0].prior_lower[100];
  const double post_width = bands[1].posterior_upper[100] - bands[1].posterior_lower[100];
  CHECK(post_width < 0.3 * prior_width);
  CHECK(std::fabs(bands[1].posterior_mean[100] - truth) < 0.02);
}

TEST_CASE("fleet report noise grows with age as sqrt(noise^2 + drift^2 age)") {
  fasp::sim::FrictionReport r;
  r.noise_std = 0.03;
  r.age_s = 100.0;
  CHECK(fasp::sim::ReportNoiseStd(r, 0.0, 50.0) == Approx(0.03));
  CHECK(fasp::sim::ReportNoiseStd(r, 0.002, 0.0) == Approx(std::sqrt(0.03 * 0.03 + 0.002 * 0.002 * 100.0)));
  CHECK(fasp::sim::ReportNoiseStd(r, 0.002, 300.0) == Approx(std::sqrt(0.03 * 0.03 + 0.002 * 0.002 * 400.0)));
}

TEST_CASE("a fleet report of a good road ahead raises the cruise speed, a bad one lowers it") {
  const std::string base = Asset("aeb_damp_asphalt.toml");
  auto pre_braking = [&](const std::string& extra) {
    const fasp::sim::Scenario s = fasp::sim::ParseScenario(base + extra, "aeb").base;
    const fasp::gp::FrictionField field(s.friction);
    fasp::sim::ClosedLoop loop(s, field);
    fasp::sim::RunOptions ro;
    ro.keep_log = false;
    return loop.Run(fasp::sim::MixSeed(1, 0), 0, ro).metrics.pre_braking_speed_mps;
  };
  // [[friction.reports]] must follow [friction]'s keys: append to the [friction] table.
  auto with_report = [&](double mu) {
    std::string t = base;
    const std::string anchor = "[camera]";
    const auto at = t.find(anchor);
    REQUIRE(at != std::string::npos);
    std::ostringstream r;
    r << "[[friction.reports]]\nat_m = 65.0\nmu = " << mu << "\nnoise_std = 0.02\nage_s = 60.0\n\n";
    t.insert(at, r.str());
    return t;
  };
  const double none = pre_braking("");
  const double good = [&] {
    const fasp::sim::Scenario s = fasp::sim::ParseScenario(with_report(0.95), "aeb").base;
    REQUIRE(s.reports.size() == 1);
    const fasp::gp::FrictionField field(s.friction);
    fasp::sim::ClosedLoop loop(s, field);
    fasp::sim::RunOptions ro;
    ro.keep_log = false;
    return loop.Run(fasp::sim::MixSeed(1, 0), 0, ro).metrics.pre_braking_speed_mps;
  }();
  const double bad = [&] {
    const fasp::sim::Scenario s = fasp::sim::ParseScenario(with_report(0.65), "aeb").base;
    const fasp::gp::FrictionField field(s.friction);
    fasp::sim::ClosedLoop loop(s, field);
    fasp::sim::RunOptions ro;
    ro.keep_log = false;
    return loop.Run(fasp::sim::MixSeed(1, 0), 0, ro).metrics.pre_braking_speed_mps;
  }();
  INFO("pre-braking speed: no report " << none << ", good " << good << ", bad " << bad << " m/s");
  CHECK(good > none + 0.5);
  CHECK(bad < none - 0.2);
}

TEST_CASE("with estimation the hit rate stays within risk + 3 sigma where the prior is right") {
  // Table I at α = 10 % (uniform damp road, the truth drawn from the prior), abs model.
  fasp::sim::Scenario s = fasp::sim::ParseScenario(Asset("aeb_damp_asphalt.toml"), "aeb").base;
  s.controller.braking_model = fasp::controller::BrakingModel::kAbs;
  const int runs = 150;
  const fasp::sim::StudyRow row = fasp::sim::RunEstimationStudy(s, runs, 7, 2);
  const double sigma = std::sqrt(0.1 * 0.9 / runs);
  INFO("hit rate off " << row.off.hit_rate << ", on " << row.on.hit_rate << ", obs/run "
                       << row.on.observations);
  CHECK(row.on.hit_rate <= 0.1 + 3.0 * sigma);
  CHECK(row.on.observations > 0.0);
}

TEST_CASE("Table I entered at 40 km/h at risk 50 %: estimation keeps the hit rate within risk + 3 sigma") {
  // At α = 50 % the bound is the posterior mean (z = 0): any bias of the observations shows
  // directly. The first slip-slope window after the TCS let go was biased +0.007 (a block
  // beyond the tyre curve's reach bounded the fit from below): 67.5 % hits over 200 runs,
  // P(truth < m_post at braking start) 68 %. Fixed seed, 300 runs per arm (binomial σ 2.9 %).
  const std::string file = std::string(FASP_SOURCE_DIR) + "/assets/estimation/table1_from_40kph.toml";
  fasp::sim::Scenario s = fasp::sim::ParseScenario(ReadFile(file), file).base;
  s.controller.risk = 0.5;
  const int runs = 300;
  const fasp::sim::StudyRow row = fasp::sim::RunEstimationStudy(s, runs, 1, 2);
  const double sigma = std::sqrt(0.5 * 0.5 / runs);
  INFO("hit rate off " << row.off.hit_rate << ", on " << row.on.hit_rate << ", slip obs/run "
                       << row.on.slip_observations << ", slip z mean " << row.on.slip_z_mean);
  CHECK(row.on.slip_observations > 1.0);
  CHECK(row.on.hit_rate <= 0.5 + 3.0 * sigma);
}

TEST_CASE(
    "estimation with the paper's full braking carries a caveat, the abs model and estimation off do not") {
  fasp::sim::Scenario s = fasp::sim::ParseScenario(Asset("aeb_damp_asphalt.toml"), "aeb").base;
  s.controller.braking_model = fasp::controller::BrakingModel::kPaper;
  s.estimation.enabled = false;
  CHECK(fasp::sim::EstimationBrakingCaveat(s).empty());
  s.estimation.enabled = true;
  CHECK(fasp::sim::EstimationBrakingCaveat(s).find("braking_model") != std::string::npos);
  s.controller.braking_model = fasp::controller::BrakingModel::kAbs;
  CHECK(fasp::sim::EstimationBrakingCaveat(s).empty());
}
