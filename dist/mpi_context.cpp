// MPI wrapper (see mpi_context.h). Funnelled threading: only the main thread of a rank
// calls MPI; worker threads never do.
#include "dist/mpi_context.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

#ifdef FASP_WITH_MPI
#include <mpi.h>
#endif

namespace fasp::dist {
namespace {

int g_rank = 0;
int g_size = 1;
int g_local_size = 1;
bool g_started = false;

#ifdef FASP_WITH_MPI
bool LaunchedByMpi() {
  // Open MPI's mpirun, PMIx (Open MPI 5, srun --mpi=pmix), PMI-1/2 (srun, MPICH's hydra).
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(v) != nullptr) return true;
  }
  return false;
}

// This process's rank as its launcher set it (Open MPI, PMIx, PMI), or -1.
int LauncherRank() {
  for (const char* v : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"}) {
    if (const char* s = std::getenv(v)) return std::atoi(s);
  }
  return -1;
}

void Check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) Abort(std::string("MPI failure in ") + what, 1);
}

void Nap() {
  std::this_thread::sleep_for(std::chrono::microseconds(200));
}

// Completes `request` by polling: MPI_Test in a tight loop for the first 2 ms (a small send
// completes at once, a large one as soon as the receiver has posted its receive, and rank 0
// must not lose time in either), then with 0.2 ms naps; false when `deadline_s` (> 0)
// passed first.
bool Wait(MPI_Request* request, const char* what, double deadline_s = 0.0) {
  const auto t0 = std::chrono::steady_clock::now();
  while (true) {
    int done = 0;
    Check(MPI_Test(request, &done, MPI_STATUS_IGNORE), what);
    if (done) return true;
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (deadline_s > 0 && waited > deadline_s) return false;
    if (waited > 2e-3) Nap();
  }
}
#endif

}  // namespace

bool BuiltWithMpi() {
#ifdef FASP_WITH_MPI
  return true;
#else
  return false;
#endif
}

void Init(int* argc, char*** argv) {
#ifdef FASP_WITH_MPI
  if (g_started || !LaunchedByMpi()) return;
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  g_started = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  // A library linked into fasp may define MPI functions of its own: Debian's sequential
  // MUMPS (under Ipopt) has stand-ins for MPI_Init, MPI_Comm_rank, MPI_Finalize and
  // MPI_Wtime that say rank 0 and do nothing. Found ahead of the MPI library, they make every
  // rank rank 0, and the job waits for ever. The top-level CMakeLists.txt links so that they
  // are not; should they be, the job ends here with the reason.
  if (const int launched = LauncherRank(); launched >= 0 && launched != g_rank) {
    const int said = g_rank;
    g_rank = launched;  // the message's "rank r of R"
    Abort(
        "MPI_Comm_rank says rank " + std::to_string(said) +
            " but the launcher started this process as rank " + std::to_string(launched) +
            ": the MPI_Comm_rank fasp calls is not the MPI library's (a library linked ahead of it, such as "
            "sequential MUMPS, defines one); link the MPI library ahead of it",
        1);
  }
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, &g_local_size);
  MPI_Comm_free(&node);
#else
  (void)argc;
  (void)argv;
  // Started by a launcher with several processes: each runs the whole command alone.
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  const char* rank = std::getenv("OMPI_COMM_WORLD_RANK");
  if (size && std::atoi(size) > 1 && rank && std::atoi(rank) == 0) {
    std::fprintf(
        stderr,
        "fasp: warning: started by mpirun with %s processes, but this fasp was built without MPI: each "
        "process runs the whole command on its own (rebuild with libopenmpi-dev installed)\n",
        size);
  }
#endif
}

void Finalize() {
#ifdef FASP_WITH_MPI
  if (!g_started) return;
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (finalized) return;
  MPI_Request barrier;
  Check(MPI_Ibarrier(MPI_COMM_WORLD, &barrier), "MPI_Ibarrier");
  Wait(&barrier, "MPI_Ibarrier");
  MPI_Finalize();
#endif
}

void FinalizeAfterFailure(int code, const std::string& message, double wait_s) {
  std::fflush(stdout);
  std::fflush(stderr);
#ifdef FASP_WITH_MPI
  if (g_started) {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) {
      MPI_Request barrier;
      Check(MPI_Ibarrier(MPI_COMM_WORLD, &barrier), "MPI_Ibarrier");
      if (!Wait(&barrier, "MPI_Ibarrier", wait_s)) {
        if (!message.empty()) Abort(message, code);
        MPI_Abort(MPI_COMM_WORLD, code);
      }
      MPI_Finalize();
    }
  }
#else
  (void)wait_s;
#endif
  if (!g_started && !message.empty()) std::fprintf(stderr, "fasp: %s\n", message.c_str());
  std::exit(code);
}

int Rank() {
  return g_rank;
}
int Size() {
  return g_size;
}
int LocalSize() {
  return g_local_size;
}

void Abort(const std::string& message, int code) {
  if (g_size > 1) {
    std::fprintf(stderr, "fasp: rank %d of %d: %s\n", g_rank, g_size, message.c_str());
  } else {
    std::fprintf(stderr, "fasp: %s\n", message.c_str());
  }
  std::fflush(stdout);
  std::fflush(stderr);
#ifdef FASP_WITH_MPI
  if (g_started) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

#ifdef FASP_WITH_MPI
void SendText(int dest, int tag, const std::string& text) {
  MPI_Request request;
  Check(MPI_Isend(text.data(), static_cast<int>(text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD, &request),
        "MPI_Isend");
  Wait(&request, "MPI_Isend");
}

std::string ReceiveText(int source, int tag) {
  MPI_Status status;
  while (true) {
    int flag = 0;
    Check(MPI_Iprobe(source < 0 ? MPI_ANY_SOURCE : source, tag, MPI_COMM_WORLD, &flag, &status),
          "MPI_Iprobe");
    if (flag) break;
    Nap();
  }
  int count = 0;
  MPI_Get_count(&status, MPI_CHAR, &count);
  std::string text(static_cast<std::size_t>(count), '\0');
  Check(MPI_Recv(text.data(), count, MPI_CHAR, status.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Recv");
  return text;
}

int Probe(int tag, int source) {
  int flag = 0;
  MPI_Status status;
  Check(MPI_Iprobe(source < 0 ? MPI_ANY_SOURCE : source, tag, MPI_COMM_WORLD, &flag, &status), "MPI_Iprobe");
  return flag ? status.MPI_SOURCE : -1;
}

std::string BroadcastText(const std::string& text) {
  long long size = static_cast<long long>(text.size());
  MPI_Request request;
  Check(MPI_Ibcast(&size, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD, &request), "MPI_Ibcast");
  Wait(&request, "MPI_Ibcast");
  std::string out = g_rank == 0 ? text : std::string(static_cast<std::size_t>(size), '\0');
  // In pieces below INT_MAX bytes.
  constexpr long long kPiece = 1LL << 30;
  for (long long off = 0; off < size; off += kPiece) {
    const int n = static_cast<int>(std::min(kPiece, size - off));
    Check(MPI_Ibcast(out.data() + off, n, MPI_CHAR, 0, MPI_COMM_WORLD, &request), "MPI_Ibcast");
    Wait(&request, "MPI_Ibcast");
  }
  return out;
}
#else
void SendText(int, int, const std::string&) {
  throw std::logic_error("fasp was built without MPI");
}
std::string ReceiveText(int, int) {
  throw std::logic_error("fasp was built without MPI");
}
int Probe(int, int) {
  throw std::logic_error("fasp was built without MPI");
}
std::string BroadcastText(const std::string& text) {
  return text;
}
#endif

}  // namespace fasp::dist
