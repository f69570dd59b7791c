// Rank 0's gather path. Under MPI every finished run passes through rank 0:
// it receives each worker's message, decodes it (sim::internal::DecodeWorkerMessage, the
// function a batch uses), stores the records by run index and answers with the next chunk
// (EncodeWork); at the end of a batch it summarises and writes runs.csv / summary.json, and
// every ≥ 1 s it writes the checkpoint.
//
// Alone (no mpirun) this measures that per-record work with synthetic rows (Google
// Benchmark). Under `mpirun -n R fasp_gather_bench CHUNK RATE SECONDS V`, ranks 1..R-1 play
// V worker ranks each (V requests in flight) with the batch's request/reply protocol,
// sending CHUNK synthetic records per message at RATE rows/s in total (0: as fast as they
// can), and rank 0 serves them with the batch's loop (drain every pending message, then
// sleep 1 ms); rank 0 prints the rows/s it gathered, the CPU time its main thread spent
// serving (per row and as a fraction of wall time) and the workers' round-trip latency.
// docs/scaling.md compares this with the rate 1,000 ranks would produce.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <deque>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "dist/mpi_context.h"
#include "results/mc_summary.h"
#include "results/run_record.h"
#include "sim/batch/mc_messages.h"

namespace {

using fasp::results::RunRecord;
using Clock = std::chrono::steady_clock;

// A run with every field set to non-round values (full-length text lines).
RunRecord Synthetic(int i) {
  RunRecord r;
  r.run_index = i;
  r.seed = 0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(i + 1);
  auto& m = r.metrics;
  m.hit = i % 17 == 0;
  m.pre_braking_speed_mps = 13.0 + 1e-3 * (i % 997) / 3.0;
  m.impact_speed_mps = m.hit ? 1.0 / 7.0 : std::numeric_limits<double>::quiet_NaN();
  m.pre_braking_gap_m = 20.0 + 1.0 / (i + 11);
  m.friction_bound = 0.6 + 1e-7 * i;
  m.true_mu_min = 0.55 + 1e-9 * i;
  m.true_mu_mean = 0.8 - 1e-9 * i;
  m.rms_jerk_mps3 = 0.9 + 1e-6 * i;
  m.p95_abs_jerk_mps3 = 2.7 + 1e-6 * i;
  m.solver_failures = i % 3;
  m.fallback_steps = i % 5;
  m.solve_time_s_total = 1e-3 * (i % 101) / 3.0;
  m.braking_work_true_J_per_kg = 250.0 + 1.0 / (i + 3);
  m.braking_work_quantile_J_per_kg = 240.0 + 1.0 / (i + 7);
  return r;
}

std::vector<RunRecord> Rows(int n, int offset = 0) {
  std::vector<RunRecord> out;
  for (int i = 0; i < n; ++i) out.push_back(Synthetic(offset + i));
  return out;
}

// Decode one worker message of `chunk` records and store them by run index.
void BM_DecodeChunk(benchmark::State& state) {
  const int chunk = static_cast<int>(state.range(0));
  fasp::sim::internal::WorkerMessage m;
  m.threads = 1;
  m.solves = 123;
  m.records = Rows(chunk);
  const std::string message = fasp::sim::internal::EncodeWorkerMessage(m);
  std::vector<RunRecord> store(static_cast<std::size_t>(chunk));
  for (auto _ : state) {
    fasp::sim::internal::WorkerMessage got;
    if (!fasp::sim::internal::DecodeWorkerMessage(message, &got)) state.SkipWithError("decode failed");
    for (RunRecord& r : got.records) store[static_cast<std::size_t>(r.run_index)] = std::move(r);
    benchmark::DoNotOptimize(store.data());
  }
  state.SetItemsProcessed(state.iterations() * chunk);
  state.SetBytesProcessed(state.iterations() * static_cast<long long>(message.size()));
}
BENCHMARK(BM_DecodeChunk)->Arg(1)->Arg(8)->Arg(64);

// The checkpoint text of n finished runs (rank 0, every >= 1 s while a batch runs).
void BM_CheckpointText(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<RunRecord> rows = Rows(n);
  for (auto _ : state) {
    std::string text = "checkpoint v4,scenario_hash=0,seed=1,runs=" + std::to_string(n) + "\n";
    for (const RunRecord& r : rows) text += fasp::results::CheckpointLine(r) + "\n";
    benchmark::DoNotOptimize(text.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_CheckpointText)->Arg(100000)->Unit(benchmark::kMillisecond);

// The end of a batch on rank 0: summary, runs.csv and summary.json text.
void BM_FinishBatch(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<RunRecord> rows = Rows(n);
  fasp::results::BatchInfo b;
  b.name = "bench";
  b.risk = 0.1;
  for (int k = 0; k < 60; ++k) b.parameters.push_back({"p." + std::to_string(k), std::to_string(k * 0.5)});
  for (auto _ : state) {
    const auto summary = fasp::results::Summarize(b, rows);
    const std::string csv = fasp::results::RunsCsv(rows);
    const std::string json = fasp::results::ToJson(summary).dump(2);
    benchmark::DoNotOptimize(csv.size() + json.size());
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_FinishBatch)->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond);

constexpr int kTagStats = 103;

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// A worker rank playing `virtual_ranks` ranks: that many requests in flight (one per rank it
// stands for, as in a batch), each a message of CHUNK records, paced to `rate` rows/s.
void Sender(int chunk, double rate, int virtual_ranks) {
  using namespace fasp::sim::internal;
  WorkerMessage m;
  m.threads = 1;
  m.solves = 100 * chunk;
  for (int k = 0; k < chunk; ++k) m.records.push_back(Synthetic((fasp::dist::Rank() - 1) * chunk + k));
  const std::string message = EncodeWorkerMessage(m);  // encoded once: the senders' CPU goes to rank 0
  std::vector<double> rtt;
  std::deque<Clock::time_point> in_flight;
  const auto t0 = Clock::now();
  long long sent = 0;
  bool stop = false;
  std::vector<int> work;
  while (!stop || !in_flight.empty()) {
    const bool due = rate <= 0 || Clock::now() >= t0 + std::chrono::duration_cast<Clock::duration>(
                                                           std::chrono::duration<double>(sent / rate));
    if (!stop && due && static_cast<int>(in_flight.size()) < virtual_ranks) {
      in_flight.push_back(Clock::now());
      fasp::dist::SendText(0, kTagResult, message);
      sent += chunk;
      continue;
    }
    if (fasp::dist::Probe(kTagWork, 0) >= 0) {
      const std::string reply = fasp::dist::ReceiveText(0, kTagWork);
      rtt.push_back(std::chrono::duration<double>(Clock::now() - in_flight.front()).count());
      in_flight.pop_front();
      if (!DecodeWork(reply, &work) || work.empty()) stop = true;
      continue;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  std::ostringstream stats;
  stats.precision(9);
  stats << rtt.size() << ' ' << Quantile(rtt, 0.5) << ' ' << Quantile(rtt, 0.99);
  fasp::dist::SendText(0, kTagStats, stats.str());
}

// Rank 0: the batch's service loop (drain every pending message, answer each, sleep 1 ms)
// for `seconds`, then "stop" to every request until each worker has sent its statistics.
int Gather(int chunk, double rate, double seconds, int virtual_ranks) {
  using namespace fasp::sim::internal;
  const int senders = fasp::dist::Size() - 1;
  std::vector<RunRecord> store(1 << 20);
  long long rows = 0, messages = 0;
  int next = 0;
  double busy_cpu_s = 0.0;
  int reported = 0;
  double rtt_median = 0.0, rtt_p99 = 0.0;
  const auto t0 = Clock::now();
  double wall = 0.0;
  while (reported < senders) {
    const double c0 = ThreadCpuSeconds();
    const bool over = std::chrono::duration<double>(Clock::now() - t0).count() > seconds;
    if (over && wall == 0.0) wall = std::chrono::duration<double>(Clock::now() - t0).count();
    for (int src = fasp::dist::Probe(kTagResult); src >= 0; src = fasp::dist::Probe(kTagResult)) {
      const std::string text = fasp::dist::ReceiveText(src, kTagResult);
      WorkerMessage m;
      if (!DecodeWorkerMessage(text, &m)) return 1;
      for (RunRecord& r : m.records)
        store[static_cast<std::size_t>(r.run_index) % store.size()] = std::move(r);
      std::vector<int> work;
      if (!over) {
        rows += static_cast<long long>(m.records.size());
        ++messages;
        for (int k = 0; k < chunk; ++k) work.push_back(next++ % (1 << 20));
      }
      fasp::dist::SendText(src, kTagWork, EncodeWork(work));
    }
    if (!over) busy_cpu_s += ThreadCpuSeconds() - c0;
    for (int src = fasp::dist::Probe(kTagStats); src >= 0; src = fasp::dist::Probe(kTagStats)) {
      std::istringstream in(fasp::dist::ReceiveText(src, kTagStats));
      long long n = 0;
      double med = 0.0, p99 = 0.0;
      in >> n >> med >> p99;
      rtt_median = std::max(rtt_median, med);
      rtt_p99 = std::max(rtt_p99, p99);
      ++reported;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(1000));
  }
  std::printf(
      "gather: %d worker ranks x %d requests in flight, chunk %d, target %s rows/s: %.2f s, %lld messages, "
      "%.0f rows/s, %.0f messages/s; rank 0 main thread CPU in the service %.1f %% of wall time (%.2f us per "
      "row); "
      "round trip median %.2f ms, p99 %.2f ms (worst worker)\n",
      senders, virtual_ranks, chunk, rate > 0 ? std::to_string(static_cast<long long>(rate)).c_str() : "max",
      wall, messages, static_cast<double>(rows) / wall, static_cast<double>(messages) / wall,
      100.0 * busy_cpu_s / wall, rows > 0 ? 1e6 * busy_cpu_s / static_cast<double>(rows) : 0.0,
      1e3 * rtt_median, 1e3 * rtt_p99);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  fasp::dist::Init(&argc, &argv);
  int rc = 0;
  if (fasp::dist::Size() > 1) {
    const int chunk = argc > 1 ? std::max(1, std::atoi(argv[1])) : 8;
    const double rate = argc > 2 ? std::atof(argv[2]) : 0.0;
    const double seconds = argc > 3 ? std::atof(argv[3]) : 5.0;
    const int virtual_ranks = argc > 4 ? std::max(1, std::atoi(argv[4])) : 1;
    const int senders = fasp::dist::Size() - 1;
    if (fasp::dist::IsRoot()) {
      rc = Gather(chunk, rate, seconds, virtual_ranks);
    } else {
      Sender(chunk, rate / senders, virtual_ranks);
    }
  } else {
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
  }
  fasp::dist::Finalize();
  return rc;
}
