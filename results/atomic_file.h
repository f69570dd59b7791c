// Atomic file output, written once for every module: a fresh temporary name in the same
// folder (exclusive create), the content written in full, fsync, rename over the target,
// then fsync of the folder. A reader (or a crash: SIGINT, SIGKILL, power loss) sees either
// the old file or the complete new one, never a partial file under the final name.
#pragma once

#include <filesystem>
#include <functional>
#include <string_view>

namespace fasp::results {

/// The prefix of every temporary name used for `target`: "<dir>/.<name>.tmp-<pid>-".
std::filesystem::path TemporaryPrefixFor(const std::filesystem::path& target);

/// Writes `content` to `path` atomically (see above). On any failure the temporary file is
/// removed, `path` is untouched, and a std::runtime_error names the path, the step and the
/// system's reason, e.g. ".../runs.csv: write failed: No space left on device".
/// `after_half` (tests only, may be empty) runs once the first half is written and flushed
/// to the temporary file; if it throws, the temporary is removed and the exception propagates.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view content,
                     const std::function<void(const std::filesystem::path& temp)>& after_half = {});

/// Copies `source` to `target` atomically (creating target's folder); nothing when both
/// name the same file. Throws FileError naming the file that cannot be read.
void CopyFileAtomic(const std::filesystem::path& source, const std::filesystem::path& target);

/// Removes the temporaries of `target` left by writers that were killed mid-write.
void RemoveStaleTemporaries(const std::filesystem::path& target);

/// Throws std::invalid_argument unless `dir` exists and is a directory ("missing output
/// directory" is bad input, exit 2, not something to create silently) — unless create is
/// true, in which case its parent must exist and `dir` is created.
void RequireOutputDir(const std::filesystem::path& dir, bool create);

}  // namespace fasp::results
