// MPI wrapper (see mpi_context.h). Funnelled threading: only the main thread of a rank
// calls MPI; worker threads never do.
#include "dist/mpi_context.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#ifdef FASP_WITH_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only (the deprecated C++ bindings warn)
#include <mpi.h>
#endif

namespace fasp::dist {
namespace {

int g_rank = 0;
int g_size = 1;
bool g_started = false;

#ifdef FASP_WITH_MPI
bool LaunchedByMpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE", "MPI_LOCALNRANKS"}) {
    if (std::getenv(v) != nullptr) return true;
  }
  return false;
}

void Check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) Abort(std::string("MPI failure in ") + what, 1);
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
  if (g_started || !LaunchedByMpirun()) return;
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  g_started = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
#else
  (void)argc;
  (void)argv;
#endif
}

void Finalize() {
#ifdef FASP_WITH_MPI
  if (!g_started) return;
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
#endif
}

int Rank() { return g_rank; }
int Size() { return g_size; }

void Abort(const std::string& message, int code) {
  if (g_size > 1) {
    std::fprintf(stderr, "fasp: rank %d of %d: %s\n", g_rank, g_size, message.c_str());
  } else {
    std::fprintf(stderr, "fasp: %s\n", message.c_str());
  }
  std::fflush(stderr);
#ifdef FASP_WITH_MPI
  if (g_started) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

#ifdef FASP_WITH_MPI
void SendText(int dest, int tag, const std::string& text) {
  Check(MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD), "MPI_Send");
}

std::string ReceiveText(int source, int tag) {
  MPI_Status status;
  Check(MPI_Probe(source, tag, MPI_COMM_WORLD, &status), "MPI_Probe");
  int count = 0;
  MPI_Get_count(&status, MPI_CHAR, &count);
  std::string text(static_cast<std::size_t>(count), '\0');
  Check(MPI_Recv(text.data(), count, MPI_CHAR, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
  return text;
}

int ProbeAny(int tag) {
  int flag = 0;
  MPI_Status status;
  Check(MPI_Iprobe(MPI_ANY_SOURCE, tag, MPI_COMM_WORLD, &flag, &status), "MPI_Iprobe");
  return flag ? status.MPI_SOURCE : -1;
}

std::string BroadcastText(const std::string& text) {
  long long size = static_cast<long long>(text.size());
  Check(MPI_Bcast(&size, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD), "MPI_Bcast");
  std::string out = g_rank == 0 ? text : std::string(static_cast<std::size_t>(size), '\0');
  // In pieces below INT_MAX bytes.
  constexpr long long kPiece = 1LL << 30;
  for (long long off = 0; off < size; off += kPiece) {
    const int n = static_cast<int>(std::min(kPiece, size - off));
    Check(MPI_Bcast(out.data() + off, n, MPI_CHAR, 0, MPI_COMM_WORLD), "MPI_Bcast");
  }
  return out;
}
#else
void SendText(int, int, const std::string&) { throw std::logic_error("fasp was built without MPI"); }
std::string ReceiveText(int, int) { throw std::logic_error("fasp was built without MPI"); }
int ProbeAny(int) { throw std::logic_error("fasp was built without MPI"); }
std::string BroadcastText(const std::string& text) { return text; }
#endif

}  // namespace fasp::dist
