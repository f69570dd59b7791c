// Wilson score interval of a binomial proportion and the report's verdict rule: is the
// prescribed risk α_T (eq. 32) met by the Monte Carlo hit rate within sampling error?
// (The paper's §IX quotes σ_MC = sqrt(p(1−p)/N); the Wilson interval is the better-behaved
// version of the same idea near 0 and 1, where Table I's 1 % and 99 % rows live.)
#pragma once

#include <cstdint>
#include <string_view>

#include "results/statistics.h"

namespace fasp::reports {

// The interval itself is the results module's (one implementation for sim and reports).
using results::Interval;
using results::kZ95;
using results::WilsonInterval;

enum class Verdict {
  kConservative,  // interval entirely below the risk: hi < α_T
  kMet,           // α_T inside the interval: lo <= α_T <= hi
  kExceeded,      // interval entirely above the risk: lo > α_T
};

/// The rule stated in the report: met when lo <= risk; conservative (a kind of met) when
/// hi < risk; exceeded when lo > risk.
Verdict RiskVerdict(const Interval& ci, double risk);

/// "conservative", "met", "exceeded".
std::string_view VerdictName(Verdict v);

}  // namespace fasp::reports
