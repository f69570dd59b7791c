// What was built: the project version and the git commit of the source tree, read at build
// time (cmake/build_info.cmake), recorded in `fasp --version` and in report provenance.
#pragma once

namespace fasp::app {

/// The project version (CMake's PROJECT_VERSION), e.g. "0.1.0".
const char* BuildVersion();
/// The 12-digit abbreviated commit, "-dirty" appended when tracked files had uncommitted
/// changes at build time, or "unknown" outside a git checkout.
const char* BuildGitCommit();

}  // namespace fasp::app
