// The estimation study's score against the true road (TruthScore): recomputed for one run
// with a dense Gaussian-process posterior (the Matérn-3/2 kernel and (16) written out with
// Eigen, not the Kalman smoother fasp uses), and the closed forms it must meet.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <unistd.h>

#include "gp/friction_field.h"
#include "gp/normal.h"
#include "sim/run/closed_loop.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/estimation_study.h"
#include "tests/support/files.h"

namespace fs = std::filesystem;

using fasp::testing::TempDir;
using fasp::testing::WriteFile;

namespace {

// Table I's AEB entered at 40 km/h on a Matérn prior 0.6–1.0 (constant envelope, no camera
// degradation): own ABS and slip-slope observations arrive as the run goes.
const std::string kAeb = R"([scenario]
name = "score"
mode = "aeb"
initial_speed_kph = 40

[friction]
lower = 0.6
upper = 1.0
length_scale_m = 15

[estimation]
enabled = true

[sim]
road_length_m = 200

[truth]
profile_csv = "mu.csv"
)";

}  // namespace

TEST_CASE("the truth score of a run equals a dense GP posterior's error against the measured road") {
  const TempDir d("dense");
  // A measured road: 0.66, down to 0.62 over 60-70 m, 0.62 on (the prior's mean is 0.8).
  WriteFile(d / "mu.csv", "s_m,mu\n-20,0.66\n60,0.66\n70,0.62\n400,0.62\n");
  WriteFile(d / "s.toml", kAeb);
  const auto s = fasp::sim::LoadScenarioFile(d / "s.toml").base;
  fasp::sim::TruthScoreOptions o;
  o.ahead_m = 30.0;
  o.step_m = 10.0;
  o.threshold = 0.15;  // between the error before the stop and after it (this run: settled at 70 m)
  const fasp::sim::StudyRow row = fasp::sim::RunEstimationStudy(s, 1, 4, 1, o);
  CHECK(row.truth == "measured (1 profile)");

  // The same run, logged, and its score recomputed from the definition.
  fasp::sim::Scenario on = s;
  on.estimation.enabled = true;
  const fasp::gp::FrictionField field(on.friction);
  fasp::sim::ClosedLoop loop(on, field);
  const std::uint64_t seed = fasp::sim::MixSeed(4, 0);
  const fasp::sim::RunLog log = loop.Run(seed, 0, fasp::sim::RunOptions{});
  const fasp::gp::FrictionProfile truth = loop.TruthOf(seed, 0);
  REQUIRE(log.observations.size() > 3);

  const double mean = 0.8;
  const double a0 = 0.2 / fasp::gp::NormalQuantile(0.975);
  const double lam = std::sqrt(3.0) / 15.0;
  auto k = [&](double x, double y) {
    const double r = lam * std::abs(x - y);
    return a0 * a0 * (1.0 + r) * std::exp(-r);
  };
  double prior_ee = 0.0, post_ee = 0.0, z = 0.0, zz = 0.0;
  long points = 0, moments = 0;
  std::vector<double> rmse, travel;
  const double s0 = log.samples.front().position_m;
  for (int j = 0; s0 + j * o.step_m <= log.samples.back().position_m; ++j) {
    const auto it =
        std::find_if(log.samples.begin(), log.samples.end(),
                     [&](const fasp::sim::PlantSample& p) { return p.position_m >= s0 + j * o.step_m; });
    const double t = it->time_s, ego = it->position_m;
    std::vector<double> xs, ys, ns;
    for (const auto& ob : log.observations) {
      if (ob.time_s > t) continue;
      xs.push_back(ob.at_m);
      ys.push_back(ob.mu);
      ns.push_back(ob.noise_std);
    }
    const int n = static_cast<int>(xs.size());
    Eigen::MatrixXd K(n, n);
    Eigen::VectorXd r(n);
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) K(a, b) = k(xs[a], xs[b]) + (a == b ? ns[a] * ns[a] : 0.0);
      r(a) = ys[a] - mean;
    }
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(K);
    const Eigen::VectorXd alpha = n ? Eigen::VectorXd(ldlt.solve(r)) : Eigen::VectorXd();
    double ee = 0.0;
    for (int q = 0; q <= 30; ++q) {
      const double x = ego + q;
      Eigen::VectorXd kx(n);
      for (int a = 0; a < n; ++a) kx(a) = k(x, xs[a]);
      const double m = mean + (n ? kx.dot(alpha) : 0.0);
      const double var = a0 * a0 - (n ? kx.dot(ldlt.solve(kx)) : 0.0);
      const double e = m - truth.At(x);
      prior_ee += (mean - truth.At(x)) * (mean - truth.At(x));
      post_ee += e * e;
      ee += e * e;
      z += e / std::sqrt(var);
      zz += e * e / var;
      ++points;
    }
    ++moments;
    rmse.push_back(std::sqrt(ee / 31.0));
    travel.push_back(j * o.step_m);
  }
  const fasp::sim::TruthScore& sc = row.score;
  CHECK(sc.moments == moments);
  CHECK(sc.points == points);
  CHECK(sc.prior_rmse == Approx(std::sqrt(prior_ee / points)).epsilon(1e-9));
  CHECK(sc.posterior_rmse == Approx(std::sqrt(post_ee / points)).epsilon(1e-6));
  const double zm = z / points;
  CHECK(sc.z_mean == Approx(zm).epsilon(1e-5).margin(1e-6));
  CHECK(sc.z_std == Approx(std::sqrt((zz - points * zm * zm) / (points - 1))).epsilon(1e-5));
  // The posterior learns the road: its error is below the prior's.
  CHECK(sc.posterior_rmse < sc.prior_rmse);
  // Settling: the travel after the last moment at or above the threshold.
  size_t last_above = rmse.size();
  for (size_t j = 0; j < rmse.size(); ++j) {
    if (rmse[j] >= o.threshold) last_above = j;
  }
  // This run settles part-way (else the threshold above no longer tests the rule).
  REQUIRE(last_above < rmse.size());
  REQUIRE(last_above + 1 < rmse.size());
  CHECK(sc.settled_runs == 1);
  CHECK(sc.settle_distance_median_m == travel[last_above + 1]);
}

TEST_CASE(
    "the truth score's closed forms: a constant road's prior error, and the settling threshold's ends") {
  const TempDir d("closed");
  WriteFile(d / "mu.csv", "s_m,mu\n-20,0.7\n400,0.7\n");
  WriteFile(d / "s.toml", kAeb);
  const auto s = fasp::sim::LoadScenarioFile(d / "s.toml").base;
  fasp::sim::TruthScoreOptions o;
  o.threshold = 10.0;  // every error is below it: every run settled from its start
  const fasp::sim::StudyRow all = fasp::sim::RunEstimationStudy(s, 3, 1, 2, o);
  // Prior mean 0.8 everywhere against 0.7 everywhere.
  CHECK(all.score.prior_rmse == Approx(0.1).epsilon(1e-12));
  CHECK(all.score.settled_runs == 3);
  CHECK(all.score.settle_distance_median_m == 0.0);
  o.threshold = 1e-9;  // no posterior is that exact
  const fasp::sim::StudyRow none = fasp::sim::RunEstimationStudy(s, 3, 1, 1, o);
  CHECK(none.score.settled_runs == 0);
  CHECK(std::isnan(none.score.settle_distance_median_m));
  // The same runs whatever the threads.
  CHECK(none.score.posterior_rmse == all.score.posterior_rmse);
  CHECK(none.score.z_std == all.score.z_std);
  fasp::sim::TruthScoreOptions bad;
  bad.step_m = 0.0;
  CHECK_THROWS_AS(fasp::sim::RunEstimationStudy(s, 1, 1, 1, bad), std::invalid_argument);
}
