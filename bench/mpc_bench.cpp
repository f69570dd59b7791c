// MPC solve-time benchmark: records the sequence of MPC problems (40) of a
// closed-loop AEB run of §IX — V0 = 60 km/h, V_ref = 70 km/h, spatially uniform friction
// with envelopes 0.6 / 1.0, risk 10 %, S* = 30 m until s = 50 m, then S* = 80 − s — made
// by applying the MPC's first step to its own prediction model (3) at 20 Hz until
// V <= V_f, and replays it through every registered backend on the same problems with
// the same warm starts: median, p95 and max solve time (wall and thread CPU) and
// iterations per backend.
//
//   fasp_mpc_bench [--benchmark_repetitions=...]
//
// Backends: every row of controller::kSolverBackends (solver_factory.h).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <time.h>

#include "controller/mpc_solver.h"
#include "controller/particle_model.h"
#include "controller/solver_factory.h"
#include "controller/supervisor.h"
#include "gp/friction_field.h"

namespace fc = fasp::controller;
namespace fg = fasp::gp;

namespace {

struct Recorded {
  fc::MpcProblem problem;
  fc::MpcSolution warm;
  bool has_warm = false;
};

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The §IX AEB run on the prediction model, recording every problem the supervisor solves
// together with the warm start it passed.
std::vector<Recorded> RecordAebRun() {
  fg::FrictionModelOptions road;
  road.envelope.lower = 0.6;
  road.envelope.upper = 1.0;
  road.spatially_uniform = true;
  const fg::FrictionField field(road);
  fc::SupervisorOptions o;  // risk 10 %, S = 10 m, δs = 0.5 m, V_ref = 70 km/h (§IX)
  fc::Supervisor sup(o, field, fc::MakeSolver("ipopt"));

  std::vector<Recorded> seq;
  double s = 0.0, v = 60.0 / 3.6, a = 0.0;
  const double dt = 0.05;  // 20 Hz
  const int substeps = 10;
  fc::MpcSolution previous;
  double previous_s = 0.0;
  bool have_previous = false;
  for (int k = 0; k < 2000 && v > o.target_speed_mps; ++k) {
    fc::StoppingRequirement req;
    if (s < 50.0) {
      req.kind = fc::StoppingRequirement::Kind::kConstantDistance;
      req.distance_m = 30.0;
    } else {
      req.kind = fc::StoppingRequirement::Kind::kObstacle;
      req.obstacle_m = 80.0;
    }
    const fc::ControlOutput& out = sup.Update({s, v, a}, req);
    if (out.solved) {
      Recorded r;
      r.problem = sup.problem();
      // The supervisor's warm start: the previous plan shifted by the distance travelled.
      if (have_previous) {
        fc::ShiftWarmStart(r.problem, previous, s - previous_s, &r.warm);
        r.has_warm = true;
      }
      seq.push_back(std::move(r));
      have_previous = !out.fallback;
      if (have_previous) {
        previous = sup.plan();
        previous_s = s;
      }
    } else {
      have_previous = false;
    }
    // Apply the command to the prediction model (3) in time (RK4, held command).
    fc::ParticleState x{s, v, a};
    for (int j = 0; j < substeps; ++j)
      x = fc::ParticleRk4Step(o.drag_per_m, o.lag_s, dt / substeps, x, out.command_mps2);
    s = x.position_m;
    v = x.speed_mps;
    a = x.accel_mps2;
  }
  return seq;
}

const std::vector<Recorded>& Sequence() {
  static const std::vector<Recorded> seq = RecordAebRun();
  return seq;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double idx = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(idx);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (idx - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

struct Summary {
  std::vector<double> wall_ms, cpu_ms, iterations;
  int failures = 0;
};

// One replay of the whole sequence through `solver`.
void Replay(fc::MpcSolver& solver, Summary* summary) {
  fc::MpcSolution sol;
  for (const Recorded& r : Sequence()) {
    const double c0 = ThreadCpuSeconds();
    const auto t0 = std::chrono::steady_clock::now();
    solver.Solve(r.problem, r.has_warm ? &r.warm : nullptr, &sol);
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = ThreadCpuSeconds();
    if (summary != nullptr) {
      summary->wall_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      summary->cpu_ms.push_back(1e3 * (c1 - c0));
      summary->iterations.push_back(sol.iterations);
      if (!sol.ok()) ++summary->failures;
    }
  }
}

void BM_Replay(benchmark::State& state, std::string name) {
  std::unique_ptr<fc::MpcSolver> solver = fc::MakeSolver(name);
  Summary summary;
  for (auto _ : state) Replay(*solver, &summary);
  const double solves = static_cast<double>(summary.wall_ms.size());
  state.counters["problems"] = static_cast<double>(Sequence().size());
  state.counters["median_ms"] = Percentile(summary.wall_ms, 0.5);
  state.counters["p95_ms"] = Percentile(summary.wall_ms, 0.95);
  state.counters["max_ms"] = Percentile(summary.wall_ms, 1.0);
  state.counters["cpu_median_ms"] = Percentile(summary.cpu_ms, 0.5);
  state.counters["cpu_p95_ms"] = Percentile(summary.cpu_ms, 0.95);
  state.counters["iter_median"] = Percentile(summary.iterations, 0.5);
  state.counters["iter_p95"] = Percentile(summary.iterations, 0.95);
  state.counters["iter_max"] = Percentile(summary.iterations, 1.0);
  state.counters["failures"] = solves > 0 ? summary.failures / (solves / Sequence().size()) : 0;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const auto& seq = Sequence();
  std::printf("recorded %zu MPC problems of the §IX AEB run (%zu warm-started)\n", seq.size(),
              static_cast<std::size_t>(
                  std::count_if(seq.begin(), seq.end(), [](const Recorded& r) { return r.has_warm; })));
  for (const fc::SolverBackendName& backend : fc::kSolverBackends) {
    const std::string name(backend.name);
    benchmark::RegisterBenchmark(("MpcReplay/" + name).c_str(), BM_Replay, name)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
