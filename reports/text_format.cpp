#include <cstdio>

#include "reports/text_format_internal.h"

namespace fasp::reports::internal {

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string Signed(double v, int decimals) {
  const std::string s = Fixed(v, decimals);
  const bool plus = s[0] != '-' && s.find_first_not_of("0.") != std::string::npos;
  return plus ? "+" + s : s;
}

}  // namespace fasp::reports::internal
