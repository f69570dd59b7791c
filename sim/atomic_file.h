// Atomic output: write to a temporary name in the same folder, flush it to the disk, then
// rename, so an interrupted run (SIGINT, SIGKILL, power loss) never leaves a half-written
// file behind: the target is either the old file or the complete new one.
#pragma once

#include <filesystem>
#include <string_view>

namespace fasp::sim {

/// Writes `content` to `path` atomically: a fresh temporary file next to it (exclusive
/// create), written in full, fsync'ed, renamed over `path`, then the folder fsync'ed.
/// On any failure the temporary file is removed, `path` is untouched, and a
/// std::runtime_error names the path, the step and the system's reason, e.g.
/// ".../runs.csv: write failed: No space left on device".
void WriteFileAtomic(const std::filesystem::path& path, std::string_view content);

/// Throws std::runtime_error unless `dir` exists and is a directory ("missing output
/// directory" is bad input, exit 2, not something to create silently) — unless
/// create is true, in which case its parent must exist.
void RequireOutputDir(const std::filesystem::path& dir, bool create);

}  // namespace fasp::sim
