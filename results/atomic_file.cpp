// Atomic file writes with the system's reason in every error (see atomic_file.h). POSIX.
#include "results/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include <fcntl.h>
#include <unistd.h>

#include "results/error.h"

namespace fasp::results {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const fs::path& path, const char* what, int err) {
  throw std::runtime_error(path.string() + ": " + what + ": " + std::strerror(err));
}

// Best effort: a folder that cannot be opened or synced (some file systems refuse) does
// not fail a write whose data is already complete under its final name.
void SyncDirectory(const fs::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

fs::path TemporaryPrefixFor(const fs::path& target) {
  return target.parent_path() /
         ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-");
}

void WriteFileAtomic(const fs::path& path, std::string_view content,
                     const std::function<void(const fs::path&)>& after_half) {
  static std::atomic<unsigned> counter{0};
  fs::path tmp = TemporaryPrefixFor(path);
  tmp += std::to_string(counter.fetch_add(1));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) Fail(path, "cannot open for writing", errno);
  auto abandon = [&](const char* what, int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    Fail(path, what, err);
  };
  auto write_all = [&](const char* p, std::size_t left) {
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
  };
  const std::size_t half = after_half ? content.size() / 2 : content.size();
  write_all(content.data(), half);
  if (after_half) {
    if (::fsync(fd) != 0) abandon("write failed (flush to disk)", errno);
    try {
      after_half(tmp);
    } catch (...) {
      ::close(fd);
      ::unlink(tmp.c_str());
      throw;
    }
    write_all(content.data() + half, content.size() - half);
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

void CopyFileAtomic(const fs::path& source, const fs::path& target) {
  std::error_code ec;
  if (fs::exists(target, ec) && fs::equivalent(source, target, ec)) return;
  std::ifstream in(source, std::ios::binary);
  if (!in) throw FileError(source.string() + ": cannot open for copying");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw FileError(source.string() + ": read error while copying");
  fs::create_directories(target.parent_path(), ec);
  if (ec) throw FileError(target.parent_path().string() + ": cannot create folder: " + ec.message());
  WriteFileAtomic(target, bytes);
}

void RemoveStaleTemporaries(const fs::path& target) {
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const std::string prefix = "." + target.filename().string() + ".tmp-";
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().filename().string().rfind(prefix, 0) == 0) {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
    }
  }
}

void RequireOutputDir(const fs::path& dir, bool create) {
  std::error_code ec;
  if (fs::is_directory(dir, ec)) return;
  if (fs::exists(dir, ec)) throw std::invalid_argument(dir.string() + ": exists and is not a directory");
  fs::path parent = dir.parent_path();
  if (!create || (!parent.empty() && !fs::is_directory(parent, ec))) {
    throw std::invalid_argument(dir.string() + ": output directory does not exist" +
                                (create ? " (nor does its parent " + parent.string() + ")" : ""));
  }
  fs::create_directory(dir, ec);
  // Another process (an MPI rank) may have created it meanwhile.
  if (ec && !fs::is_directory(dir))
    throw std::invalid_argument(dir.string() + ": cannot create: " + ec.message());
}

}  // namespace fasp::results
