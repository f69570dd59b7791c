// Benchmarks of the gp module: friction-work statistics (22)-(23) on typical tails
// (called at every control update of every Monte Carlo run), the posterior with a few
// observations, the true-friction sampler on a 400 m grid at 0.25 m, and Φ / Φ^{-1}.
// Run: fasp_gp_bench [--benchmark_filter=Work]
#include <cstdint>

#include <benchmark/benchmark.h>

#include "gp/friction_field.h"
#include "gp/friction_sampler.h"
#include "gp/normal.h"
#include "gp/normal_rng.h"

namespace gp = fasp::gp;

namespace {

// §IX damp asphalt: 0.6 .. 1.0, spatially uniform.
gp::FrictionModelOptions Uniform() {
  gp::FrictionModelOptions o;
  o.spatially_uniform = true;
  return o;
}

// Matérn-3/2, ℓ = 15 m, constant envelope, full camera confidence: closed form (47).
gp::FrictionModelOptions Stationary() {
  return gp::FrictionModelOptions{};
}

// Matérn with camera 0.6 at 100 m and a sigmoid step of the envelope width
// (0.6 .. 1.0 → 0.1 .. 0.3 at 200 m, width 5 m): the general sweep.
gp::FrictionModelOptions CameraAndStep() {
  gp::FrictionModelOptions o;
  o.envelope.steps.push_back({200.0, 5.0, 0.1, 0.3});
  o.camera.confidence_at_view = 0.6;
  return o;
}

void Work(benchmark::State& state, gp::FrictionModelOptions options) {
  const gp::FrictionField field(options);
  const double tail_m = static_cast<double>(state.range(0));
  // Ego 160 m, tail starting 10 m ahead (the end of the MPC horizon, §IX).
  const double ego = 160.0, from = ego + 10.0;
  double shift = 0.0;
  for (auto _ : state) {
    const gp::WorkStats w = field.Work(from + shift, from + shift + tail_m, ego + shift);
    benchmark::DoNotOptimize(w);
    shift = shift > 5.0 ? 0.0 : shift + 0.5;  // move along the road like the closed loop
  }
}

void WorkWithObservations(benchmark::State& state) {
  gp::FrictionModelOptions o = CameraAndStep();
  for (int i = 0; i < state.range(0); ++i) {
    o.observations.push_back({150.0 + 5.0 * i, 0.75, 0.02});
  }
  const gp::FrictionField field(o);
  for (auto _ : state) {
    benchmark::DoNotOptimize(field.Work(170.0, 200.0, 160.0));
  }
}

// Bound (37) at one node, as the supervisor queries it per MPC node: straight from the
// field (re-factorising with observations) and from one PlanningPosterior.
void LowerBound(benchmark::State& state) {
  gp::FrictionModelOptions o = CameraAndStep();
  for (int i = 0; i < state.range(0); ++i) o.observations.push_back({150.0 + 5.0 * i, 0.75, 0.02});
  const gp::FrictionField field(o);
  double s = 160.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(field.Lower(s, 160.0, 0.1));
    s = s > 170.0 ? 160.0 : s + 0.5;
  }
}

void LowerBoundFromPosterior(benchmark::State& state) {
  gp::FrictionModelOptions o = CameraAndStep();
  for (int i = 0; i < state.range(0); ++i) o.observations.push_back({150.0 + 5.0 * i, 0.75, 0.02});
  const gp::FrictionField field(o);
  const gp::PlanningPosterior post = field.Posterior(160.0);
  double s = 160.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(post.Lower(s, 0.1));
    s = s > 170.0 ? 160.0 : s + 0.5;
  }
}

void Sample(benchmark::State& state, gp::FrictionModelOptions options) {
  std::uint64_t seed = 1;
  for (auto _ : state) {
    const gp::FrictionProfile p = gp::SampleTrueFriction(options, 0.0, 400.0, 0.25, seed++);
    benchmark::DoNotOptimize(p.mu.data());
  }
  state.counters["nodes"] = 1601;
}

void Quantile(benchmark::State& state) {
  double p = 0.01;
  for (auto _ : state) {
    benchmark::DoNotOptimize(gp::NormalQuantile(p));
    p = p > 0.98 ? 0.01 : p + 0.0137;
  }
}

void Cdf(benchmark::State& state) {
  double x = -3.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(gp::NormalCdf(x));
    x = x > 3.0 ? -3.0 : x + 0.0137;
  }
}

void Normals(benchmark::State& state) {
  gp::NormalRng rng(3);
  for (auto _ : state) benchmark::DoNotOptimize(rng());
}

}  // namespace

BENCHMARK_CAPTURE(Work, uniform, Uniform())->Arg(5)->Arg(30)->Arg(80);
BENCHMARK_CAPTURE(Work, matern_stationary, Stationary())->Arg(5)->Arg(30)->Arg(80);
BENCHMARK_CAPTURE(Work, matern_camera06_step, CameraAndStep())->Arg(5)->Arg(30)->Arg(80);
BENCHMARK(WorkWithObservations)->Arg(1)->Arg(5)->Arg(20);
BENCHMARK(LowerBound)->Arg(0)->Arg(5);
BENCHMARK(LowerBoundFromPosterior)->Arg(5);
BENCHMARK_CAPTURE(Sample, uniform_400m_0p25m, Uniform());
BENCHMARK_CAPTURE(Sample, matern_400m_0p25m, CameraAndStep());
BENCHMARK(Quantile);
BENCHMARK(Cdf);
BENCHMARK(Normals);

BENCHMARK_MAIN();
