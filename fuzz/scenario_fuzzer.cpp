// libFuzzer target: scenario reader + a short closed loop (fuzz/scenario_fuzz_target.h).
// Built by `make fuzz` with Debian clang, -fsanitize=fuzzer,address,undefined.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz/scenario_fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Scenario files are a few kB; longer inputs only slow the search down.
  if (size > 16384) return -1;
  fasp::fuzz::RunScenarioInput(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
