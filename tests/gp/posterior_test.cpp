// Tests of the GP posterior (16) from noisy point observations (gp::PlanningPosterior):
// prior far from the data, shrinkage toward the data, agreement with an independent
// dense computation (explicit matrix inverse), and the posterior friction work.
#include <cmath>
#include <random>
#include <thread>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "gp/friction_field.h"
#include "reference_field.h"

namespace gp = fasp::gp;
namespace ref = fasp::gp::reference;

namespace {

constexpr double kZ975 = 1.959963984540054;
constexpr double kG = 9.81;

gp::FrictionModelOptions WithObservations() {
  gp::FrictionModelOptions o;
  o.envelope.lower = 0.6;
  o.envelope.upper = 1.0;
  o.envelope.steps.push_back({60.0, 3.0, 0.1, 0.3});
  o.envelope.steps.push_back({100.0, 0.0, 0.5, 0.9});
  o.camera.view_distance_m = 60.0;
  o.camera.confidence_at_view = 0.6;
  o.observations = {
      {-5.0, 0.7, 0.03}, {20.0, 0.9, 0.02}, {47.3, 0.85, 0.05}, {52.0, 0.8, 0.01}, {140.0, 0.6, 0.02}};
  return o;
}

}  // namespace

TEST_CASE("posterior equals the prior far from the observations") {
  gp::FrictionModelOptions o;
  o.observations = {{0.0, 0.95, 0.02}, {10.0, 0.9, 0.02}, {20.0, 0.97, 0.02}};
  gp::FrictionModelOptions prior_only = o;
  prior_only.observations.clear();
  const gp::FrictionField field(o), prior(prior_only);
  for (double s : {400.0, 1000.0, -400.0}) {
    INFO("s = " << s);
    CHECK(field.PosteriorMean(s, 0.0) == Approx(prior.PosteriorMean(s, 0.0)).margin(1e-12));
    CHECK(field.PosteriorStd(s, 0.0) == Approx(prior.PosteriorStd(s, 0.0)).epsilon(1e-12));
  }
  const gp::WorkStats w = field.Work(500.0, 560.0, 0.0), wp = prior.Work(500.0, 560.0, 0.0);
  CHECK(w.mean_J_per_kg == Approx(wp.mean_J_per_kg).epsilon(1e-12));
  CHECK(w.std_J_per_kg == Approx(wp.std_J_per_kg).epsilon(1e-12));
}

TEST_CASE("posterior shrinks toward the data near an observation") {
  gp::FrictionModelOptions o;  // prior 0.8 ± 0.2
  o.observations = {{50.0, 0.95, 0.01}};
  const gp::FrictionField field(o);
  const gp::FrictionField prior{gp::FrictionModelOptions{}};
  const double m50 = field.PosteriorMean(50.0, 0.0), m60 = field.PosteriorMean(60.0, 0.0);
  CHECK(std::fabs(m50 - 0.95) < 0.01);  // data much more precise than the prior
  CHECK(m60 > 0.8);
  CHECK(m60 < m50);
  CHECK(field.PosteriorStd(50.0, 0.0) < 0.01);
  CHECK(field.PosteriorStd(60.0, 0.0) < prior.PosteriorStd(60.0, 0.0));
  CHECK(field.PosteriorStd(60.0, 0.0) > field.PosteriorStd(50.0, 0.0));
  // The work over a tail containing the observation is larger and less uncertain.
  const gp::WorkStats w = field.Work(40.0, 70.0, 0.0), wp = prior.Work(40.0, 70.0, 0.0);
  CHECK(w.mean_J_per_kg > wp.mean_J_per_kg);
  CHECK(w.std_J_per_kg < wp.std_J_per_kg);
}

TEST_CASE("posterior matches an independent dense computation at random points") {
  const gp::FrictionModelOptions o = WithObservations();
  for (const auto& [ego, hold] :
       {std::pair{0.0, gp::kNoHold}, std::pair{30.0, gp::kNoHold}, std::pair{30.0, 50.0}}) {
    const gp::FrictionField field(o);
    const gp::PlanningPosterior post = field.Posterior(ego, hold);
    ref::Field rf{o, kZ975, ego};
    rf.hold = hold;  // occlusion: held prior, observations beyond the hold unseen
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> where(-30.0, 200.0);
    for (int i = 0; i < 60; ++i) {
      const double s = where(rng), t = where(rng);
      INFO("ego " << ego << ", hold " << hold << ", s = " << s << ", t = " << t);
      CHECK(post.Mean(s) == Approx(rf.PostMean(s)).margin(1e-11));
      CHECK(post.Covariance(s, t) == Approx(rf.PostCov(s, t)).margin(1e-12));
      CHECK(post.Std(s) == Approx(std::sqrt(rf.PostCov(s, s))).margin(1e-11));
      CHECK(field.PosteriorMean(s, ego, hold) == post.Mean(s));
      CHECK(field.Lower(s, ego, 0.1, hold) == post.Lower(s, 0.1));
    }
  }
}

TEST_CASE(
    "posterior friction work matches brute force with observations before and inside and after the "
    "interval") {
  struct Case {
    double ego, from, to, hold;
    bool uniform;
    bool stationary;
  };
  for (const Case& c :
       {Case{10.0, 5.0, 130.0, gp::kNoHold, false, false}, Case{10.0, 5.0, 130.0, 80.0, false, false},
        Case{10.0, 5.0, 130.0, gp::kNoHold, true, false}, Case{10.0, 5.0, 130.0, 45.0, true, false},
        Case{10.0, 5.0, 130.0, gp::kNoHold, false, true}, Case{10.0, 25.0, 90.0, 60.0, false, true}}) {
    gp::FrictionModelOptions o = WithObservations();
    o.spatially_uniform = c.uniform;
    if (c.stationary) {
      o.envelope.steps.clear();
      o.camera.confidence_at_view = 1.0;
    }
    const gp::FrictionField field(o);
    const gp::WorkStats w = field.Work(c.from, c.to, c.ego, c.hold);
    const ref::BruteWork b = ref::BruteForce(ref::Field{o, kZ975, c.ego}, c.from, c.to, c.hold, {}, 0.1);
    INFO("uniform " << c.uniform << ", stationary " << c.stationary << ", hold " << c.hold);
    CHECK(w.mean_J_per_kg == Approx(kG * b.mean).epsilon(1e-9));
    CHECK(w.std_J_per_kg == Approx(kG * std::sqrt(b.var)).epsilon(1e-9));
  }
}

TEST_CASE("a shared field gives identical results from several threads") {
  const gp::FrictionField field(WithObservations());
  const gp::WorkStats expected = field.Work(15.0, 95.0, 10.0);
  std::vector<double> means(4), stds(4);
  std::vector<std::thread> threads;
  for (int k = 0; k < 4; ++k) {
    threads.emplace_back([&, k] {
      gp::WorkStats w{};
      for (int i = 0; i < 200; ++i) w = field.Work(15.0, 95.0, 10.0);
      means[k] = w.mean_J_per_kg;
      stds[k] = w.std_J_per_kg;
    });
  }
  for (auto& t : threads) t.join();
  for (int k = 0; k < 4; ++k) {
    CHECK(means[k] == expected.mean_J_per_kg);
    CHECK(stds[k] == expected.std_J_per_kg);
  }
}

TEST_CASE("state-space posterior matches the dense reference with hundreds of unsorted observations") {
  // 300 observations in random order, some at the same position, noise 0.005 .. 0.1, on the
  // nonstationary road with camera 0.6; spatially varying and uniform kernels, with and
  // without an occlusion hold.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> where(-20.0, 160.0), mu(0.4, 1.0), noise(0.005, 0.1);
  gp::FrictionModelOptions o = WithObservations();
  o.observations.clear();
  for (int i = 0; i < 300; ++i) o.observations.push_back({where(rng), mu(rng), noise(rng)});
  o.observations.push_back(o.observations[17]);  // an exact duplicate position
  o.observations.back().mu += 0.05;
  for (bool uniform : {false, true}) {
    for (double hold : {gp::kNoHold, 90.0}) {
      o.spatially_uniform = uniform;
      const gp::FrictionField field(o);
      const double ego = 12.0;
      const gp::PlanningPosterior post = field.Posterior(ego, hold);
      ref::Field rf{o, kZ975, ego};
      rf.hold = hold;
      const Eigen::MatrixXd inv = rf.ObsInverse();
      const Eigen::VectorXd alpha = inv * rf.Residual();
      std::uniform_real_distribution<double> q(-40.0, 220.0);
      for (int k = 0; k < 40; ++k) {
        const double s = q(rng), t = q(rng);
        INFO("uniform " << uniform << ", hold " << hold << ", s = " << s << ", t = " << t);
        const Eigen::VectorXd cs = rf.Cross(s), ct = rf.Cross(t);
        CHECK(post.Mean(s) == Approx(rf.Mean(s) + cs.dot(alpha)).margin(1e-10));
        CHECK(post.Std(s) == Approx(std::sqrt(std::max(0.0, rf.K(s, s) - cs.dot(inv * cs)))).margin(1e-9));
        CHECK(post.Covariance(s, t) == Approx(rf.K(s, t) - cs.dot(inv * ct)).margin(1e-10));
      }
      const gp::WorkStats w = post.Work(30.0, 75.0);
      const ref::BruteWork b = ref::BruteForce(rf, 30.0, 75.0, hold, {}, 0.25);
      INFO("work, uniform " << uniform << ", hold " << hold);
      CHECK(w.mean_J_per_kg == Approx(kG * b.mean).epsilon(1e-8));
      CHECK(w.std_J_per_kg == Approx(kG * std::sqrt(std::max(0.0, b.var))).epsilon(1e-6));
    }
  }
}

TEST_CASE("per-call queries reuse the thread's posterior and equal a fresh one for every ego and hold") {
  gp::FrictionModelOptions o = WithObservations();  // camera 0.6: the posterior depends on the ego
  const gp::FrictionField field(o);
  for (double ego : {0.0, 25.0, 0.0}) {
    for (double hold : {gp::kNoHold, 50.0}) {
      const gp::PlanningPosterior fresh(field, ego, hold);
      for (double s : {-10.0, 30.0, 49.0, 80.0}) {
        INFO("ego " << ego << ", hold " << hold << ", s " << s);
        CHECK(field.Lower(s, ego, 0.1, hold) == fresh.Lower(s, 0.1));
        CHECK(field.PosteriorMean(s, ego, hold) == fresh.Mean(s));
      }
      CHECK(field.Work(20.0, 70.0, ego, hold).std_J_per_kg == fresh.Work(20.0, 70.0).std_J_per_kg);
    }
  }
  // c_view = 1: one posterior serves every ego.
  o.camera.confidence_at_view = 1.0;
  const gp::FrictionField flat(o);
  const gp::PlanningPosterior at0(flat, 0.0);
  CHECK(flat.Lower(60.0, 33.0, 0.1) == at0.Lower(60.0, 0.1));
  CHECK(&flat.CachedPosterior(5.0) == &flat.CachedPosterior(77.0));
  // A copy of the field is a different field for the cache.
  const gp::FrictionField copy = flat;
  CHECK(&copy.CachedPosterior(5.0) != nullptr);
  CHECK(copy.Lower(60.0, 33.0, 0.1) == at0.Lower(60.0, 0.1));
}
