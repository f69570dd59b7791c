#include "app/assets_dir.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace fasp::app {

std::string DefaultAssetsDir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("FASP_ASSETS_DIR"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "share/fasp/assets";
  return (exe.parent_path().parent_path() / "share" / "fasp" / "assets").lexically_normal().string();
}

}  // namespace fasp::app
