// The MPI world of this process, or a world of one when fasp was built without MPI or was
// not started by mpirun (then the binary behaves exactly as a single process). Only rank 0
// writes files and prints; every rank runs the same command so that each Monte Carlo batch
// is a collective step (sim/monte_carlo.cpp holds the scheduling). Messages are text: the
// results module's record lines, which carry every field at full precision.
#pragma once

#include <string>

namespace fasp::dist {

/// True when fasp was compiled against MPI.
bool BuiltWithMpi();

/// Initialises MPI when built with it and started by mpirun/srun (an Open MPI, PMI or PMIx
/// launch environment); otherwise nothing. Call once from main before anything else.
void Init(int* argc, char*** argv);
/// MPI_Finalize when Init started MPI. Safe to call twice.
void Finalize();

/// This process's rank and the number of ranks (0 and 1 without MPI).
int Rank();
int Size();
inline bool IsRoot() { return Rank() == 0; }

/// Prints "fasp: <message>" (rank prefix when there are several) on stderr and ends every
/// rank of the job with exit status `code` (MPI_Abort), or std::exit without MPI.
[[noreturn]] void Abort(const std::string& message, int code);

/// Point-to-point text messages (MPI_COMM_WORLD). Throw std::logic_error without MPI.
void SendText(int dest, int tag, const std::string& text);
/// Blocking receive from `source` with `tag`.
std::string ReceiveText(int source, int tag);
/// Non-blocking probe for any message with `tag`; returns its source or -1.
int ProbeAny(int tag);
/// Rank 0's `text` on every rank.
std::string BroadcastText(const std::string& text);

}  // namespace fasp::dist
