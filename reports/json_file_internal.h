// The report reads its JSON inputs through the results module (results/json_file.h):
// errors name the file, the key and, for syntax errors, the parse position. Internal names
// kept for the report's readers.
#pragma once

#include "results/json_file.h"

namespace fasp::reports::internal {

using results::Fields;
using results::ParseJson;
using results::ReadJsonFile;
using results::ReadTextFile;

}  // namespace fasp::reports::internal
