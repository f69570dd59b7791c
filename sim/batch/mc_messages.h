// The messages of the Monte Carlo batch under MPI (monte_carlo.h describes the
// protocol). Shared by the batch (sim/batch/monte_carlo.cpp) and the benchmark of rank 0's gather
// path (bench/gather_bench.cpp), so the benchmark decodes exactly what a batch decodes.
#pragma once

#include <string>
#include <vector>

#include "results/run_record.h"

namespace fasp::sim::internal {

/// Worker -> rank 0: the records finished since the rank's last message, with a request
/// for more work ("more") or as its last message of the batch ("final").
constexpr int kTagResult = 101;
/// Rank 0 -> worker: run indices "i j k ..." or "stop".
constexpr int kTagWork = 102;

struct WorkerMessage {
  /// The sender's worker threads (rank 0 sizes its chunks by them).
  int threads = 1;
  bool final = false;
  /// MPC solves of the records' runs.
  long long solves = 0;
  std::vector<results::RunRecord> records;
};

/// "threads T more|final\n" + results::EncodeRecordMessage(solves, records).
std::string EncodeWorkerMessage(const WorkerMessage& message);
/// Inverse of EncodeWorkerMessage; false when malformed.
bool DecodeWorkerMessage(const std::string& text, WorkerMessage* message);

/// "i j k " for a chunk of run indices, "stop" for none.
std::string EncodeWork(const std::vector<int>& runs);
/// Inverse of EncodeWork: the indices, empty for "stop"; false when malformed.
bool DecodeWork(const std::string& text, std::vector<int>* runs);

}  // namespace fasp::sim::internal
