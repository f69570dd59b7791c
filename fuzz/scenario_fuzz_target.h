// The body of the scenario fuzzer (fuzz/scenario_fuzzer.cpp) and of its regression test
// (tests/sim/fuzz_regression_test.cpp): parse arbitrary bytes as a scenario file, and if
// they are a valid scenario, run a short closed loop on it (a few control steps).
// Contract: bad input is a ScenarioError or std::invalid_argument (`fasp` exits 2); any
// other exception, a signal, a sanitizer report or a hang is a finding.
#pragma once

#include <algorithm>
#include <stdexcept>
#include <string>
#include <string_view>

#include "gp/friction_field.h"
#include "sim/run/closed_loop.h"
#include "sim/run/seeding.h"
#include "sim/scenario/scenario.h"

namespace fasp::fuzz {

/// Control updates simulated per input (keeps one input at milliseconds).
inline constexpr double kControlSteps = 4.0;

/// The name the input is parsed under: a file in assets/scenarios/ when the source tree is
/// known, so that `extends = "acc_snow_ice.toml"` and `vehicle = "van"` in the corpus (the
/// shipped files) resolve as they do for the shipped files.
#ifdef FASP_SOURCE_DIR
inline const std::string kFuzzSourceName = std::string(FASP_SOURCE_DIR) + "/assets/scenarios/fuzz.toml";
#else
inline const std::string kFuzzSourceName = "fuzz.toml";
#endif

/// Returns false when the bytes are rejected as bad input, true when they parsed and the
/// short run completed. Throws whatever else escapes (the finding).
inline bool RunScenarioInput(std::string_view bytes, const std::string& source_name = kFuzzSourceName) {
  sim::ScenarioSet set;
  try {
    set = sim::ParseScenario(std::string(bytes), source_name);
  } catch (const sim::ScenarioError&) {
    return false;
  } catch (const std::invalid_argument&) {
    return false;
  }
  // The last combination of a sweep exercises the override path; without a sweep it is
  // the base scenario.
  sim::Scenario s = set.combinations.empty() ? set.base : set.combinations.back();
  s.sim.max_time_s = std::min(s.sim.max_time_s, kControlSteps / s.sim.control_rate_hz);
  const gp::FrictionField field(s.friction);
  sim::ClosedLoop loop(s, field);
  sim::RunOptions options;
  options.keep_log = true;
  options.keep_plans = true;
  loop.Run(sim::MixSeed(s.monte_carlo.seed, 0), 0, options);
  return true;
}

}  // namespace fasp::fuzz
