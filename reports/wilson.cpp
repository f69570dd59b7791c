// The risk verdict from the Wilson interval (see wilson.h).
#include "reports/wilson.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fasp::reports {

Verdict RiskVerdict(const Interval& ci, double risk) {
  if (ci.hi < risk) return Verdict::kConservative;
  if (ci.lo <= risk) return Verdict::kMet;
  return Verdict::kExceeded;
}

std::string_view VerdictName(Verdict v) {
  switch (v) {
    case Verdict::kConservative:
      return "conservative";
    case Verdict::kMet:
      return "met";
    case Verdict::kExceeded:
      return "exceeded";
  }
  return "?";
}

}  // namespace fasp::reports
