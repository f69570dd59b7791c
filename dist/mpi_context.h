// The MPI world of this process, or a world of one when fasp was built without
// MPI or was not started by mpirun/srun (then the binary behaves exactly as one process).
// Only rank 0 writes files and prints; every rank runs the same command, so each Monte
// Carlo batch is a collective step (sim/batch/monte_carlo.cpp holds the scheduling). Messages are
// text: the results module's record lines, which carry every field at full precision.
//
// Waiting is done by polling (MPI_Test/MPI_Iprobe with 0.2 ms sleeps; a send polls without
// sleeping for its first 2 ms), never in a blocking MPI call: Open MPI's blocking calls spin
// a core, which would take it from the worker threads of the same rank (or of a rank
// sharing the node).
#pragma once

#include <string>

namespace fasp::dist {

/// True when fasp was compiled against MPI.
bool BuiltWithMpi();

/// Initialises MPI (MPI_THREAD_FUNNELED: only the main thread calls MPI) when built with it
/// and started by a launcher (Open MPI, PMI or PMIx environment); otherwise nothing. Call
/// once from main before anything else.
void Init(int* argc, char*** argv);
/// Ends MPI when Init started it: a polled barrier (every rank has finished; rank 0 may
/// still be drawing figures while the others wait without spinning), then MPI_Finalize.
/// Safe to call twice.
void Finalize();
/// The end of a rank that failed with bad input or a runtime error: when every rank meets
/// the same failure (bad input is read by all) they all arrive here within `wait_s`, rank 0
/// alone has printed its message and the job ends with `code`. Otherwise some rank is still
/// working: this rank prints `message` (when not empty, as Abort does) and aborts the job
/// (MPI_Abort with `code`).
[[noreturn]] void FinalizeAfterFailure(int code, const std::string& message, double wait_s = 5.0);

/// This process's rank, the number of ranks, and the number of ranks on this node (0, 1,
/// 1 without MPI).
int Rank();
int Size();
int LocalSize();
inline bool IsRoot() {
  return Rank() == 0;
}

/// Prints "fasp: <message>" (with "rank r of R: " when there are several) on stderr and
/// ends every rank of the job with exit status `code` (MPI_Abort), or std::exit without MPI.
[[noreturn]] void Abort(const std::string& message, int code);

/// Point-to-point text messages (MPI_COMM_WORLD). They throw std::logic_error without MPI.
/// Send: returns when the buffer may be reused (polled).
void SendText(int dest, int tag, const std::string& text);
/// Receive from `source` (-1: any) with `tag`, polling until it arrives.
std::string ReceiveText(int source, int tag);
/// Non-blocking probe for a message with `tag` from `source` (-1: any); its source or -1.
int Probe(int tag, int source = -1);
/// Rank 0's `text` on every rank (polled non-blocking broadcast).
std::string BroadcastText(const std::string& text);

}  // namespace fasp::dist
