// Where the shipped scenario files and calibration suite are found at run time:
// no source path is compiled into fasp, so an installed fasp works without the source tree.
#pragma once

#include <string>

namespace fasp::app {

/// The assets folder (holding scenarios/, calibration/, paper/), first match of:
///   1. the environment variable FASP_ASSETS_DIR, when set and non-empty;
///   2. <folder of the fasp executable>/../share/fasp/assets — the installed layout
///      (`cmake --install`: bin/fasp, share/fasp/assets) and the build tree's (build/app/fasp,
///      build/share/fasp/assets, a link to the source tree's assets made by CMake).
/// When neither exists it returns the second path anyway, so that the error a command prints
/// names the folder it looked in.
std::string DefaultAssetsDir();

}  // namespace fasp::app
