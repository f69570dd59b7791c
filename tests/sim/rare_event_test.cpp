// Tests of the rare-event estimator (sim/studies/rare_event.h) on the idealised stopping event of
// (18)-(26), W_f < K over a stretch of a sampled road, whose probability the GP gives in
// closed form: the estimate at 1e-6 against the exact value, the coverage of its interval
// by repetition, the likelihood ratio against the densities, and plain Monte Carlo.
#include "sim/studies/rare_event.h"

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "gp/friction_sampler.h"
#include "gp/matern_kernel.h"
#include "gp/normal.h"
#include "sim/batch/monte_carlo.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"

namespace gp = fasp::gp;
namespace sim = fasp::sim;

namespace {

// A damp road (0.6–1.0), Matérn ℓ = 15 m or spatially uniform, and the stretch [50, 80] m.
sim::TruthGrid DampRoad(bool uniform) {
  sim::TruthGrid t;
  t.options.envelope.lower = 0.6;
  t.options.envelope.upper = 1.0;
  t.options.length_scale_m = 15.0;
  t.options.spatially_uniform = uniform;
  t.start_m = 0.0;
  t.end_m = 120.0;
  t.step_m = 0.5;
  return t;
}

struct Idealised {
  sim::TruthGrid truth;
  std::vector<double> c;  // g × node weights of ∫ over the stretch
  double mean = 0.0, std = 0.0;
  double threshold = 0.0;  // K with P(W < K) = p
  double p = 0.0;

  Idealised(bool uniform, double from, double to, double probability)
      : truth(DampRoad(uniform)), p(probability) {
    const std::size_t n =
        static_cast<std::size_t>(std::lround((truth.end_m - truth.start_m) / truth.step_m)) + 1;
    c = gp::NodeIntegralWeights(truth.start_m, truth.step_m, n, from, to);
    const gp::FrictionField field(truth.options);
    // Exact moments of the discrete functional: Σ c_i m_i, Σ c_i c_j a0_i a0_j k0(s_i − s_j).
    double var = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      c[i] *= gp::kGravity_mps2;
      mean += c[i] * field.PriorMean(truth.start_m + i * truth.step_m);
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (c[i] == 0.0) continue;
      for (std::size_t j = 0; j < n; ++j) {
        if (c[j] == 0.0) continue;
        const double si = truth.start_m + i * truth.step_m, sj = truth.start_m + j * truth.step_m;
        const double k0 = uniform ? 1.0 : gp::Matern32(std::abs(si - sj), truth.options.length_scale_m);
        var += c[i] * c[j] * field.PhysicalAmplitude(si) * field.PhysicalAmplitude(sj) * k0;
      }
    }
    std = std::sqrt(var);
    threshold = mean + std * gp::NormalQuantile(p);
  }

  sim::StageRunner Runner() const {
    return [this](std::uint64_t stage_seed, int runs, const sim::InnovationProposal& q) {
      std::vector<sim::StageSample> out(static_cast<std::size_t>(runs));
      const std::size_t count = truth.innovations();
      for (int i = 0; i < runs; ++i) {
        const gp::FrictionProfile road = truth.Realise(q.Draw(count, sim::MixSeed(stage_seed, i)));
        double w = 0.0;
        for (std::size_t k = 0; k < c.size(); ++k) w += c[k] * road.mu[k];
        sim::StageSample& s = out[static_cast<std::size_t>(i)];
        s.margin_J_per_kg = w - threshold;
        s.hit = s.margin_J_per_kg <= 0.0;
        s.friction_event = s.hit;
      }
      return out;
    };
  }
  std::vector<std::vector<double>> Basis(int windows) const {
    return sim::WorkWindowBasis(truth, 50.0, 80.0, windows);
  }
};

}  // namespace

TEST_CASE("the proposal's log-weight is log p(z) - log q(z) of the mixture densities") {
  const sim::TruthGrid road = DampRoad(false);
  const auto basis = sim::WorkWindowBasis(road, 50.0, 80.0, 3);
  REQUIRE(basis.size() == 3);
  for (std::size_t a = 0; a < 3; ++a) {
    for (std::size_t b = 0; b < 3; ++b) {
      double dot = 0.0;
      for (std::size_t i = 0; i < basis[a].size(); ++i) dot += basis[a][i] * basis[b][i];
      CHECK(dot == Approx(a == b ? 1.0 : 0.0).margin(1e-12));
    }
  }
  sim::InnovationProposal q;
  q.basis = basis;
  q.shift = {-2.0, -1.5, 0.5};
  q.defensive = 0.1;
  const std::size_t n = road.innovations();
  const std::vector<double> z = q.Draw(n, 12345);
  // log N(z; 0, I) − log[(1 − λ) N(z; θ, I) + λ N(z; 0, I)], θ = Σ t_k d_k, term by term.
  std::vector<double> theta(n, 0.0);
  for (std::size_t k = 0; k < 3; ++k)
    for (std::size_t i = 0; i < n; ++i) theta[i] += q.shift[k] * basis[k][i];
  double log_p = 0.0, log_q_shift = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    log_p += -0.5 * z[i] * z[i];
    log_q_shift += -0.5 * (z[i] - theta[i]) * (z[i] - theta[i]);
  }
  const double direct = log_p - std::log(0.9 * std::exp(log_q_shift - log_p) + 0.1) - log_p;
  CHECK(q.LogWeight(z) == Approx(direct).margin(1e-9));
  sim::InnovationProposal nominal;
  nominal.basis = basis;
  nominal.shift = {0.0, 0.0, 0.0};
  CHECK(nominal.Draw(n, 99) == gp::DrawInnovations(n, 99));
  CHECK(nominal.LogWeight(z) == 0.0);
}

TEST_CASE(
    "cross-entropy importance sampling finds the exact 1e-6 of the idealised stop within its interval") {
  for (bool uniform : {true, false}) {
    const Idealised event(uniform, 50.0, 80.0, 1e-6);
    sim::RareEventOptions o;
    o.runs = 4000;
    o.level_runs = 1000;
    o.seed = 11;
    const sim::RareEventResult r =
        sim::EstimateRareEvent(o, event.truth.innovations(), event.Basis(3), event.Runner());
    INFO((uniform ? "uniform" : "Matérn") << ": p = " << r.hit.p << " [" << r.hit.lo << ", " << r.hit.hi
                                          << "], levels " << r.levels.size() << ", runs " << r.runs_total);
    CHECK(r.converged);
    CHECK(r.runs_total <= 20000);
    REQUIRE(r.hit.relative_error.has_value());
    CHECK(*r.hit.relative_error <= 0.2);
    // Within 3 standard errors (the 95 % half-width is 1.96 of them).
    const double se = (r.hit.hi - r.hit.p) / 1.959963984540054;
    CHECK(std::abs(r.hit.p - event.p) <= 3.0 * se);
  }
}

TEST_CASE("the estimator's 95 % interval covers the exact probability in about 95 % of repetitions") {
  // 200 independent estimates of 1e-4 on the Matérn road at small budgets; the coverage of
  // a nominal 95 % interval must lie in [0.90, 0.99] (its binomial σ is 1.5 points).
  const Idealised event(false, 50.0, 80.0, 1e-4);
  const auto basis = event.Basis(3);
  int covered = 0, repetitions = 200;
  for (int k = 0; k < repetitions; ++k) {
    sim::RareEventOptions o;
    o.runs = 400;
    o.level_runs = 300;
    o.seed = 1000 + static_cast<std::uint64_t>(k);
    const sim::RareEventResult r =
        sim::EstimateRareEvent(o, event.truth.innovations(), basis, event.Runner());
    if (r.hit.lo <= event.p && event.p <= r.hit.hi) ++covered;
  }
  const double coverage = static_cast<double>(covered) / repetitions;
  INFO("coverage " << coverage);
  CHECK(coverage >= 0.90);
  CHECK(coverage <= 0.99);
}

TEST_CASE("plain Monte Carlo through the same machinery agrees with the exact 1e-2") {
  const Idealised event(false, 50.0, 80.0, 1e-2);
  sim::RareEventOptions o;
  o.method = sim::RareEventMethod::kMonteCarlo;
  o.runs = 20000;
  o.seed = 3;
  const sim::RareEventResult r =
      sim::EstimateRareEvent(o, event.truth.innovations(), event.Basis(3), event.Runner());
  CHECK(r.levels.empty());
  CHECK(r.hit.lo <= event.p);
  CHECK(event.p <= r.hit.hi);
}

TEST_CASE("rare-event options out of range name the field") {
  sim::RareEventOptions o;
  o.runs = 0;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("runs = 0"));
  o = {};
  o.elite_fraction = 0.7;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("elite_fraction"));
  o = {};
  o.defensive = 1.0;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("defensive"));
  CHECK(sim::ParseRareEventMethod("ce-is") == sim::RareEventMethod::kCrossEntropy);
  CHECK(!sim::ParseRareEventMethod("splitting").has_value());
}

namespace {

fasp::sim::Scenario ClosedLoopRoad() {
  const std::string text = R"([scenario]
name = "aeb rare-event test"
mode = "aeb"
initial_speed_kph = 60

[friction]
lower = 0.6
upper = 1.0
length_scale_m = 15.0

[controller]
risk = 0.02
)";
  return fasp::sim::ParseScenario(text, "inline.toml").base;
}

}  // namespace

TEST_CASE(
    "closed loop: importance sampling agrees with plain Monte Carlo at 2 % within the combined intervals") {
  const fasp::sim::Scenario sc = ClosedLoopRoad();
  fasp::sim::McOptions batch;
  batch.jobs = 2;
  batch.progress = false;
  sim::RareEventOptions mc;
  mc.method = sim::RareEventMethod::kMonteCarlo;
  mc.runs = 2000;
  mc.seed = 5;
  const sim::RareEventRun plain = sim::RunRareEvent(sc, mc, batch);
  sim::RareEventOptions is;
  is.runs = 1000;
  is.level_runs = 300;
  is.seed = 6;
  const sim::RareEventRun weighted = sim::RunRareEvent(sc, is, batch);
  const auto& a = plain.result.hit;
  const auto& b = weighted.result.hit;
  INFO("plain " << a.p << " [" << a.lo << ", " << a.hi << "], IS " << b.p << " [" << b.lo << ", " << b.hi
                << "] in " << weighted.result.runs_total << " runs");
  REQUIRE(a.hits > 5);
  REQUIRE(weighted.result.converged);
  // Standard errors from the 95 % half-widths; the difference within 1.96 of their combination.
  const double se_a = 0.5 * (a.hi - a.lo) / 1.959963984540054, se_b = (b.hi - b.p) / 1.959963984540054;
  CHECK(std::abs(a.p - b.p) <= 1.959963984540054 * std::sqrt(se_a * se_a + se_b * se_b));
  // Friction events are at most α by construction (25): the weighted estimate agrees.
  CHECK(weighted.result.friction_event.lo <= sc.controller.risk);
}

TEST_CASE("closed loop: the rare-event rows and estimate are the same for any --jobs") {
  const fasp::sim::Scenario sc = ClosedLoopRoad();
  sim::RareEventOptions o;
  o.runs = 80;
  o.level_runs = 60;
  o.max_levels = 3;
  o.seed = 9;
  fasp::sim::McOptions one, two;
  one.jobs = 1;
  two.jobs = 2;
  one.progress = two.progress = false;
  const sim::RareEventRun a = sim::RunRareEvent(sc, o, one);
  const sim::RareEventRun b = sim::RunRareEvent(sc, o, two);
  CHECK(fasp::results::RareEventRunsCsv(a.rows) == fasp::results::RareEventRunsCsv(b.rows));
  CHECK(fasp::results::ToJson(a.summary).dump() == fasp::results::ToJson(b.summary).dump());
  CHECK(a.rows.size() == static_cast<std::size_t>(a.result.runs_total));
}
