// Atomic file writes (exclusive temporary + write + fsync + rename + folder fsync) with
// the system's reason in every error, and output-directory checks.
#include "sim/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace fasp::sim {
namespace {

[[noreturn]] void Fail(const std::filesystem::path& path, const char* what, int err) {
  throw std::runtime_error(path.string() + ": " + what + ": " + std::strerror(err));
}

// Best effort: a folder that cannot be opened or synced (some file systems refuse) does
// not fail a write whose data is already complete under its final name.
void SyncDirectory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

void WriteFileAtomic(const std::filesystem::path& path, std::string_view content) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = path;
  tmp += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) Fail(path, "cannot open for writing", errno);
  auto abandon = [&](const char* what, int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    Fail(path, what, err);
  };
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      abandon("write failed", errno);
    }
    if (n == 0) abandon("write failed", EIO);
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  // Delayed allocation reports a full disk only here on some file systems.
  if (::fsync(fd) != 0) abandon("write failed (flush to disk)", errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    Fail(path, "write failed (close)", err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    Fail(path, "cannot rename into place", err);
  }
  SyncDirectory(path.parent_path());
}

void RequireOutputDir(const std::filesystem::path& dir, bool create) {
  std::error_code ec;
  if (std::filesystem::is_directory(dir, ec)) return;
  if (std::filesystem::exists(dir, ec)) {
    throw std::invalid_argument(dir.string() + ": exists and is not a directory");
  }
  std::filesystem::path parent = dir.parent_path();
  if (!create || (!parent.empty() && !std::filesystem::is_directory(parent, ec))) {
    throw std::invalid_argument(dir.string() + ": output directory does not exist" +
                                (create ? " (nor does its parent " + parent.string() + ")" : ""));
  }
  std::filesystem::create_directory(dir, ec);
  if (ec) throw std::invalid_argument(dir.string() + ": cannot create: " + ec.message());
}

}  // namespace fasp::sim
