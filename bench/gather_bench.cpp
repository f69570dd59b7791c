// Rank 0's gather path (issue 16 §3): the records of every run pass through rank 0, which
// decodes each worker's message (results::DecodeRecordMessage), stores the records, and at
// the end encodes them for the broadcast, summarises and writes runs.csv / summary.json.
// Alone this measures that per-record work with synthetic rows (Google Benchmark); under
// `mpirun -n R` ranks 1..R-1 send synthetic chunk messages to rank 0 as fast as they can
// and rank 0 serves them with the same probe/receive/decode loop as a batch, so the printed
// rows/s is the gather throughput including the MPI transport. docs/scaling.md compares it
// with the rate 1,000 ranks would produce.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "dist/mpi_context.h"
#include "results/mc_summary.h"
#include "results/run_record.h"

namespace {

using fasp::results::RunRecord;

// A run with every field set to non-round values (full-length text lines).
RunRecord Synthetic(int i) {
  RunRecord r;
  r.run_index = i;
  r.seed = 0x9e3779b97f4a7c15ULL * (i + 1);
  auto& m = r.metrics;
  m.hit = i % 17 == 0;
  m.pre_braking_speed_mps = 13.0 + 1e-3 * (i % 997) / 3.0;
  m.impact_speed_mps = m.hit ? 1.0 / 7.0 : std::numeric_limits<double>::quiet_NaN();
  m.pre_braking_gap_m = std::numeric_limits<double>::quiet_NaN();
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
  const std::string message = fasp::results::EncodeRecordMessage(123, Rows(chunk));
  std::vector<RunRecord> store(chunk);
  for (auto _ : state) {
    long long solves = 0;
    std::vector<RunRecord> got;
    if (!fasp::results::DecodeRecordMessage(message, &solves, &got)) state.SkipWithError("decode failed");
    for (RunRecord& r : got) store[r.run_index] = std::move(r);
    benchmark::DoNotOptimize(store.data());
  }
  state.SetItemsProcessed(state.iterations() * chunk);
  state.SetBytesProcessed(state.iterations() * static_cast<long long>(message.size()));
}
BENCHMARK(BM_DecodeChunk)->Arg(1)->Arg(8)->Arg(64);

// The end of a batch on rank 0: encode all records for the broadcast, summarise, runs.csv.
void BM_FinishBatch(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<RunRecord> rows = Rows(n);
  fasp::results::BatchInfo b;
  b.name = "bench";
  b.risk = 0.1;
  for (int k = 0; k < 60; ++k) b.parameters.push_back({"p." + std::to_string(k), std::to_string(k * 0.5)});
  for (auto _ : state) {
    const std::string all = fasp::results::EncodeRecordMessage(0, rows);
    const auto summary = fasp::results::Summarize(b, rows);
    const std::string csv = fasp::results::RunsCsv(rows);
    const std::string json = fasp::results::ToJson(summary).dump(2);
    benchmark::DoNotOptimize(all.size() + csv.size() + json.size());
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_FinishBatch)->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond);

// Under mpirun: ranks 1..R-1 send `messages` chunks of `chunk` records each; rank 0
// receives, decodes and stores them. Prints rank 0's rows/s.
int MpiGather(int chunk, int messages) {
  const int ranks = fasp::dist::Size();
  constexpr int kTag = 101;
  if (fasp::dist::Rank() != 0) {
    const std::string message =
        fasp::results::EncodeRecordMessage(0, Rows(chunk, (fasp::dist::Rank() - 1) * chunk));
    for (int m = 0; m < messages; ++m) fasp::dist::SendText(0, kTag, message);
    return 0;
  }
  const long long expected = static_cast<long long>(ranks - 1) * messages;
  std::vector<RunRecord> store(static_cast<std::size_t>(ranks - 1) * chunk);
  long long received = 0, rows = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (received < expected) {
    const int src = fasp::dist::ProbeAny(kTag);
    if (src < 0) continue;
    const std::string text = fasp::dist::ReceiveText(src, kTag);
    long long solves = 0;
    std::vector<RunRecord> got;
    if (!fasp::results::DecodeRecordMessage(text, &solves, &got)) return 1;
    for (RunRecord& r : got) store[r.run_index] = std::move(r);
    rows += static_cast<long long>(got.size());
    ++received;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("gather: %d senders, %lld messages of %d records: %.3f s, %.0f rows/s, %.0f messages/s\n", ranks - 1,
              received, chunk, s, rows / s, received / s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  fasp::dist::Init(&argc, &argv);
  int rc = 0;
  if (fasp::dist::Size() > 1) {
    const int chunk = argc > 1 ? std::atoi(argv[1]) : 8;
    const int messages = argc > 2 ? std::atoi(argv[2]) : 20000;
    rc = MpiGather(chunk, messages);
  } else {
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
  }
  fasp::dist::Finalize();
  return rc;
}
