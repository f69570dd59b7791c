// Tests of the sequential (Kalman-filter) conditioning of closed-loop estimation:
// observations behind the ego folded one by one into gp::ObservationFilter, the rest (fleet
// reports ahead, the newest own observations) given explicitly, answer every query at or
// ahead of the filtered state exactly as the dense posterior (16) on all observations.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "tests/gp/reference_field.h"

namespace gp = fasp::gp;
namespace ref = fasp::gp::reference;

namespace {

constexpr double kZ975 = 1.959963984540054;
constexpr double kG = 9.81;

struct Split {
  gp::FrictionModelOptions all;  // every observation (dense reference)
  gp::FrictionField filtered;    // prefix filtered, the rest explicit
  double x0 = 0.0;               // last filtered position
};

// 80 own observations on [-20, 60) (sorted: they arrive along the road), 10 fleet reports on
// [70, 160]; those at <= cut are filtered.
Split Make(bool uniform, double cut, bool camera, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> own(-20.0, 60.0), ahead(70.0, 160.0), mu(0.5, 1.0),
      noise(0.01, 0.08);
  gp::FrictionModelOptions o;
  o.envelope.lower = 0.6;
  o.envelope.upper = 1.0;
  o.envelope.steps.push_back({100.0, 3.0, 0.3, 0.5});
  o.spatially_uniform = uniform;
  if (camera) {
    o.camera.view_distance_m = 60.0;
    o.camera.confidence_at_view = 0.6;
  }
  std::vector<gp::FrictionObservation> obs;
  for (int i = 0; i < 80; ++i) obs.push_back({own(rng), mu(rng), noise(rng)});
  std::sort(obs.begin(), obs.end(), [](const auto& a, const auto& b) { return a.at_m < b.at_m; });
  obs.push_back(obs[20]);  // a repeated position
  obs.back().mu -= 0.1;
  std::stable_sort(obs.begin(), obs.end(), [](const auto& a, const auto& b) { return a.at_m < b.at_m; });
  for (int i = 0; i < 10; ++i) obs.push_back({ahead(rng), mu(rng), noise(rng)});
  std::stable_sort(obs.begin(), obs.end(), [](const auto& a, const auto& b) { return a.at_m < b.at_m; });
  gp::FrictionModelOptions prior = o;
  o.observations = obs;
  gp::FrictionField field(prior);
  gp::ObservationFilter filter(field);
  std::vector<gp::FrictionObservation> rest;
  for (const auto& ob : obs) {
    if (ob.at_m <= cut && rest.empty()) {
      filter.Add(ob);
    } else {
      rest.push_back(ob);
    }
  }
  REQUIRE(filter.count() > 10);
  field.ReplaceObservations(rest, filter.state());
  return Split{o, field, filter.last_m()};
}

}  // namespace

TEST_CASE("filtered observations behind the ego give the dense posterior ahead of them") {
  for (bool uniform : {false, true}) {
    for (bool camera : {false, true}) {
      for (double hold : {gp::kNoHold, 120.0}) {
        const double ego = 45.0;
        const Split sp = Make(uniform, 40.0, camera, 11);
        const gp::PlanningPosterior post = sp.filtered.Posterior(ego, hold);
        ref::Field rf{sp.all, kZ975, ego};
        rf.hold = hold;
        const Eigen::MatrixXd inv = rf.ObsInverse();
        const Eigen::VectorXd alpha = inv * rf.Residual();
        std::mt19937_64 rng(5);
        std::uniform_real_distribution<double> q(sp.x0, 220.0);
        for (int k = 0; k < 30; ++k) {
          const double s = k == 0 ? sp.x0 : q(rng), t = q(rng);
          INFO("uniform " << uniform << ", camera " << camera << ", hold " << hold << ", s = " << s
                          << ", t = " << t);
          const Eigen::VectorXd cs = rf.Cross(s), ct = rf.Cross(t);
          CHECK(post.Mean(s) == Approx(rf.Mean(s) + cs.dot(alpha)).margin(1e-9));
          CHECK(post.Std(s) == Approx(std::sqrt(std::max(0.0, rf.K(s, s) - cs.dot(inv * cs)))).margin(1e-9));
          CHECK(post.Covariance(s, t) == Approx(rf.K(s, t) - cs.dot(inv * ct)).margin(1e-9));
        }
        // The work over the tail, against the same field conditioned on everything at once
        // (itself checked against brute force in posterior_test.cpp).
        const gp::FrictionField full(sp.all);
        for (auto [from, to] : {std::pair{ego, 110.0}, std::pair{sp.x0, 60.0}, std::pair{70.0, 200.0}}) {
          const gp::WorkStats a = post.Work(from, to), b = full.Work(from, to, ego, hold);
          INFO("work on [" << from << ", " << to << "], uniform " << uniform << ", camera " << camera
                           << ", hold " << hold);
          CHECK(a.mean_J_per_kg == Approx(b.mean_J_per_kg).epsilon(1e-9));
          CHECK(a.std_J_per_kg == Approx(b.std_J_per_kg).epsilon(1e-9));
          const ref::BruteWork bf = ref::BruteForce(rf, from, to, hold, {}, 0.5);
          CHECK(a.mean_J_per_kg == Approx(kG * bf.mean).epsilon(1e-6));
        }
      }
    }
  }
}

TEST_CASE("a filtered state with no explicit observations predicts forward like the dense posterior") {
  const Split sp = Make(false, 1000.0, false, 3);  // everything filtered, reports included
  const gp::PlanningPosterior post = sp.filtered.Posterior(sp.x0 + 5.0);
  ref::Field rf{sp.all, kZ975, sp.x0 + 5.0};
  const Eigen::MatrixXd inv = rf.ObsInverse();
  const Eigen::VectorXd alpha = inv * rf.Residual();
  for (double s : {sp.x0, sp.x0 + 1.0, sp.x0 + 30.0, sp.x0 + 300.0}) {
    const Eigen::VectorXd cs = rf.Cross(s);
    CHECK(post.Mean(s) == Approx(rf.Mean(s) + cs.dot(alpha)).margin(1e-9));
    CHECK(post.Std(s) == Approx(std::sqrt(rf.K(s, s) - cs.dot(inv * cs))).margin(1e-9));
    // The per-call functions answer from the same conditioned posterior: with no explicit
    // observations left the filtered state still conditions them (it once fell back to the
    // prior mean in PosteriorMean, and so in the lead's m_lead = mean of (28)).
    const double ego = sp.x0 + 5.0;
    CHECK(sp.filtered.PosteriorMean(s, ego) == Approx(rf.Mean(s) + cs.dot(alpha)).margin(1e-9));
    CHECK(sp.filtered.PosteriorStd(s, ego) == Approx(post.Std(s)).margin(1e-12));
    CHECK(sp.filtered.Lower(s, ego, 0.1) == Approx(post.Lower(s, 0.1)).margin(1e-12));
  }
  REQUIRE(std::abs(post.Mean(sp.x0 + 1.0) - sp.filtered.PriorMean(sp.x0 + 1.0)) > 1e-3);  // the test can fail
}

TEST_CASE("the filtered posterior refuses what it cannot answer") {
  const Split sp = Make(false, 40.0, false, 11);
  const gp::PlanningPosterior post = sp.filtered.Posterior(45.0);
  CHECK_THROWS_AS(post.Mean(sp.x0 - 1.0), std::invalid_argument);
  CHECK_THROWS_AS(post.Work(sp.x0 - 1.0, 50.0), std::invalid_argument);
  CHECK_THROWS_AS(sp.filtered.Posterior(sp.x0 - 1.0), std::invalid_argument);  // ego behind the state
  gp::ObservationFilter f(sp.filtered);
  f.Add({10.0, 0.8, 0.02});
  CHECK_THROWS_AS(f.Add({9.0, 0.8, 0.02}), std::invalid_argument);
  CHECK_THROWS_AS(f.Add({11.0, 0.8, 0.0}), std::invalid_argument);
}
