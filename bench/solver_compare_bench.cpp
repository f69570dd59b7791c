// Backend comparison for the MPC problem (40): generates >= 10,000 MPC
// problems met by closed loops on the MPC's own prediction model at 20 Hz
// (tests/support/problem_sequences.h: AEB runs of §IX at risks 1, 5, 10, 50, 99 % and
// friction means 0.8 / 0.5 / 0.3, some with terminal bounds pushed towards
// infeasibility, in-horizon stops at 9.5-10 m; ACC-like runs with a braking lead, a
// shrinking available distance and a low-friction patch in m_lower), and replays them
// through every backend MakeSolver knows, in the same process, each backend warm-started
// as the supervisor does it: from its own last successful solution of the same sequence,
// shifted by the distance travelled since (controller::ShiftWarmStart: states, commands
// and the backend's multipliers). --shift=node replays with the older one-node shift
// (controller::ShiftSolution) instead. Prints per backend median / p95 / max solve time (wall, steady_clock,
// and thread CPU time), iterations and statuses; against the first backend ("ipopt"):
// status agreement, max |ΔV|, |Δu|, relative ΔJ on problems both solved, the count beyond
// the agreement tolerances (1e-5 m/s, 1e-4 m/s², 1e-6), and the speed ratio.
//
//   fasp_solver_compare_bench [--repeats=6] [--seed=7] [--shift=distance|node]
//                             [--benchmark_filter=...]
//
// --repeats scales the number of problems (about 1,900 per repeat).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <time.h>

#include "controller/fast_solver.h"
#include "controller/mpc_solver.h"
#include "controller/solver_factory.h"
#include "tests/support/problem_sequences.h"

namespace fc = fasp::controller;
namespace ts = fasp::test_support;

namespace {

struct Problems {
  std::vector<ts::ProblemSequence> sequences;
  std::size_t count = 0;
};

int g_repeats = 6;
std::uint64_t g_seed = 7;
bool g_shift_by_node = false;

const Problems& AllProblems() {
  static const Problems problems = [] {
    Problems p;
    // The closed loops are driven by the fast backend (any backend would do: the
    // problems, not the plans, are what is compared); failures brake fully.
    auto driver = fc::MakeFastSolver();
    for (const auto& spec : ts::StandardSequenceMix(g_repeats, g_seed)) {
      p.sequences.push_back(ts::GenerateSequence(spec, *driver));
      p.count += p.sequences.back().size();
    }
    return p;
  }();
  return problems;
}

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double idx = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(idx);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (idx - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double Mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

struct Result {
  fc::TerminalKind terminal;
  double initial_speed_mps;
  fc::SolveStatus status;
  int iterations;
  double objective;
  std::vector<double> speed, command;
};

struct Replay {
  std::vector<double> wall_us, cpu_us, iterations;
  std::vector<Result> results;  // in problem order
  std::map<fc::SolveStatus, int> statuses;
};

std::map<std::string, Replay>& Replays() {
  static std::map<std::string, Replay> r;
  return r;
}

void RunReplay(fc::MpcSolver& solver, Replay* out) {
  const Problems& all = AllProblems();
  out->results.reserve(all.count);
  fc::MpcSolution sol, warm;
  ts::WarmStarter starter;
  for (const auto& seq : all.sequences) {
    bool have_warm = false;
    starter.Reset();
    for (std::size_t k = 0; k < seq.size(); ++k) {
      const fc::MpcProblem& p = seq.problems[k];
      const fc::MpcSolution* w =
          g_shift_by_node ? (have_warm ? &warm : nullptr) : starter.For(p, seq.positions_m[k]);
      const double c0 = ThreadCpuSeconds();
      const auto t0 = std::chrono::steady_clock::now();
      solver.Solve(p, w, &sol);
      const auto t1 = std::chrono::steady_clock::now();
      const double c1 = ThreadCpuSeconds();
      out->wall_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      out->cpu_us.push_back(1e6 * (c1 - c0));
      out->iterations.push_back(sol.iterations);
      out->statuses[sol.status]++;
      out->results.push_back({p.terminal, p.initial_speed_mps, sol.status, sol.iterations, sol.objective,
                              sol.speed_mps, sol.command_mps2});
      starter.Record(sol, seq.positions_m[k]);
      have_warm = sol.ok();
      if (have_warm) {
        warm = sol;
        fc::ShiftSolution(&warm);
      }
    }
  }
}

void BM_Replay(benchmark::State& state, std::string name) {
  std::unique_ptr<fc::MpcSolver> solver = fc::MakeSolver(name);
  Replay replay;
  for (auto _ : state) {
    replay = Replay{};
    RunReplay(*solver, &replay);
  }
  state.counters["problems"] = static_cast<double>(replay.wall_us.size());
  state.counters["median_us"] = Percentile(replay.wall_us, 0.5);
  state.counters["p95_us"] = Percentile(replay.wall_us, 0.95);
  state.counters["max_us"] = Percentile(replay.wall_us, 1.0);
  state.counters["cpu_median_us"] = Percentile(replay.cpu_us, 0.5);
  state.counters["iter_median"] = Percentile(replay.iterations, 0.5);
  state.counters["iter_p95"] = Percentile(replay.iterations, 0.95);
  state.counters["iter_max"] = Percentile(replay.iterations, 1.0);
  Replays()[name] = std::move(replay);
}

void PrintReport() {
  const auto& replays = Replays();
  if (replays.empty()) return;
  std::printf("\n%-6s %8s | %9s %9s %9s | %9s %9s %9s | %5s %5s %5s %5s | %s\n", "solver", "problems",
              "wall med", "p95", "max", "cpu med", "p95", "max", "it md", "p95", "max", "mean", "statuses");
  for (const fc::SolverBackendName& backend : fc::kSolverBackends) {
    const std::string name(backend.name);
    auto it = replays.find(name);
    if (it == replays.end()) continue;
    const Replay& r = it->second;
    std::printf("%-6s %8zu | %7.1fus %7.1fus %7.1fus | %7.1fus %7.1fus %7.1fus | %5.0f %5.0f %5.0f %5.2f |",
                name.c_str(), r.wall_us.size(), Percentile(r.wall_us, 0.5), Percentile(r.wall_us, 0.95),
                Percentile(r.wall_us, 1.0), Percentile(r.cpu_us, 0.5), Percentile(r.cpu_us, 0.95),
                Percentile(r.cpu_us, 1.0), Percentile(r.iterations, 0.5), Percentile(r.iterations, 0.95),
                Percentile(r.iterations, 1.0), Mean(r.iterations));
    for (const auto& [status, count] : r.statuses)
      std::printf(" %s=%d", std::string(fc::ToString(status)).c_str(), count);
    std::printf("\n");
  }
  auto ref_it = replays.find(std::string(fc::kSolverBackends[0].name));
  if (ref_it == replays.end()) return;
  const Replay& ref = ref_it->second;
  for (const auto& [name, r] : replays) {
    if (name == ref_it->first || r.results.size() != ref.results.size()) continue;
    std::map<std::pair<std::string, std::string>, int> confusion;
    // Disagreements by terminal kind (0 none, 1 tail bound, 2 in-horizon stop), and for
    // both-solved differences which backend found the lower objective.
    std::map<int, int> status_diff_by_kind, beyond_by_kind;
    int lower_here = 0, lower_ref = 0;
    int both = 0, beyond = 0, status_equal = 0;
    std::vector<double> dv_all, du_all, dj_all;
    for (std::size_t k = 0; k < ref.results.size(); ++k) {
      const Result& a = ref.results[k];
      const Result& b = r.results[k];
      confusion[{std::string(fc::ToString(a.status)), std::string(fc::ToString(b.status))}]++;
      if (a.status == b.status)
        ++status_equal;
      else
        status_diff_by_kind[static_cast<int>(a.terminal)]++;
      if (a.status != fc::SolveStatus::kSuccess || b.status != fc::SolveStatus::kSuccess) continue;
      ++both;
      double dv = 0.0, du = 0.0;
      for (std::size_t i = 0; i < a.speed.size(); ++i) dv = std::max(dv, std::abs(a.speed[i] - b.speed[i]));
      for (std::size_t i = 0; i < a.command.size(); ++i)
        du = std::max(du, std::abs(a.command[i] - b.command[i]));
      const double dj = std::abs(a.objective - b.objective) / std::max(1.0, std::abs(a.objective));
      dv_all.push_back(dv);
      du_all.push_back(du);
      dj_all.push_back(dj);
      if (dv > 1e-5 || du > 1e-4 || dj > 1e-6) {
        ++beyond;
        beyond_by_kind[static_cast<int>(a.terminal)]++;
        (b.objective < a.objective ? lower_here : lower_ref)++;
      }
    }
    std::printf("\n%s vs %s on %zu problems: same status %d (%.2f %%)\n", name.c_str(), ref_it->first.c_str(),
                ref.results.size(), status_equal,
                100.0 * status_equal / static_cast<double>(ref.results.size()));
    for (const auto& [key, count] : confusion)
      std::printf("  %s %-16s %s %-16s %6d\n", ref_it->first.c_str(), key.first.c_str(), name.c_str(),
                  key.second.c_str(), count);
    std::printf(
        "  both solved %d: |dV| max %.2e p99 %.2e | |du| max %.2e p99 %.2e | rel dJ max %.2e p99 %.2e\n",
        both, Percentile(dv_all, 1.0), Percentile(dv_all, 0.99), Percentile(du_all, 1.0),
        Percentile(du_all, 0.99), Percentile(dj_all, 1.0), Percentile(dj_all, 0.99));
    std::printf(
        "  beyond tolerance (1e-5 m/s, 1e-4 m/s^2, 1e-6 rel): %d of %d (lower objective: %s %d, %s %d)\n",
        beyond, both, name.c_str(), lower_here, ref_it->first.c_str(), lower_ref);
    const char* kinds[] = {"none", "tail bound", "in-horizon stop"};
    for (const auto& [kind, count] : status_diff_by_kind)
      std::printf("  status differs, terminal %s: %d\n", kinds[kind], count);
    for (const auto& [kind, count] : beyond_by_kind)
      std::printf("  beyond tolerance, terminal %s: %d\n", kinds[kind], count);
    const double wall_ratio = Percentile(ref.wall_us, 0.5) / Percentile(r.wall_us, 0.5);
    const double cpu_ratio = Percentile(ref.cpu_us, 0.5) / Percentile(r.cpu_us, 0.5);
    double ref_total = 0.0, total = 0.0;
    for (double x : ref.cpu_us) ref_total += x;
    for (double x : r.cpu_us) total += x;
    std::printf("  speed ratio %s/%s: median wall %.1fx, median cpu %.1fx, total cpu %.1fx\n",
                ref_it->first.c_str(), name.c_str(), wall_ratio, cpu_ratio, ref_total / total);
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--repeats=", 0) == 0) {
      g_repeats = std::atoi(arg.c_str() + 10);
      if (g_repeats < 1) throw std::invalid_argument("--repeats=" + arg.substr(10) + " (allowed: >= 1)");
    } else if (arg.rfind("--seed=", 0) == 0) {
      g_seed = std::strtoull(arg.c_str() + 7, nullptr, 10);
    } else if (arg == "--shift=node" || arg == "--shift=distance") {
      g_shift_by_node = arg == "--shift=node";
    } else {
      std::fprintf(
          stderr,
          "unknown argument %s (allowed: --repeats=N --seed=S --shift=distance|node, benchmark flags)\n",
          arg.c_str());
      return 2;
    }
  }
  const Problems& all = AllProblems();
  std::printf(
      "generated %zu MPC problems in %zu closed-loop sequences (repeats %d, seed %llu); "
      "warm starts shifted by %s\n",
      all.count, all.sequences.size(), g_repeats, static_cast<unsigned long long>(g_seed),
      g_shift_by_node ? "one node" : "the distance travelled");
  for (const fc::SolverBackendName& backend : fc::kSolverBackends) {
    const std::string name(backend.name);
    benchmark::RegisterBenchmark(("SolverCompare/" + name).c_str(), BM_Replay, name)
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  PrintReport();
  return 0;
}
