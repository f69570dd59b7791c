// Temporary folders and whole-file reading and writing for tests.
#pragma once

#include <filesystem>
#include <string>

namespace fasp::testing {

/// A fresh, empty folder <temp>/fasp-<tag>-<pid>-<n> (n counts the folders this process
/// made, so two with the same tag never meet), removed with everything in it when the
/// object goes out of scope. Converts to its path, and `dir / "x"` names a file in it.
class TempDir {
 public:
  explicit TempDir(const std::string& tag = "test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  operator const std::filesystem::path&() const { return path_; }
  std::filesystem::path operator/(const std::filesystem::path& rel) const { return path_ / rel; }
  /// Writes `text` to path()/rel (its folders created) and returns that file.
  std::filesystem::path Write(const std::filesystem::path& rel, const std::string& text) const;

 private:
  std::filesystem::path path_;
};

/// The file's bytes. Throws std::runtime_error naming the file when it cannot be read.
std::string ReadFile(const std::filesystem::path& file);
/// Writes `text` to `file` (binary; its folder created), replacing it. Throws
/// std::runtime_error naming the file when it cannot be written.
void WriteFile(const std::filesystem::path& file, const std::string& text);

}  // namespace fasp::testing
