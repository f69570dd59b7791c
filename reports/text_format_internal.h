// Text formatting shared by the report's sections: escaping for HTML and fixed-point numbers.
#pragma once

#include <string>
#include <string_view>

#include "reports/html_escape.h"

namespace fasp::reports::internal {

/// Text escaped for HTML element content and attribute values.
inline std::string E(std::string_view s) {
  return HtmlEscape(s);
}

/// v with `decimals` digits after the point; a value that rounds to zero prints without a
/// minus sign ("-0.0" reads like a sign error).
std::string Fixed(double v, int decimals);

/// Fixed with a leading '+' on a value that is not zero.
std::string Signed(double v, int decimals);

}  // namespace fasp::reports::internal
