// Numbers as the reports print them: fixed decimals, "-" for an undefined value (NaN: a ratio of
// nothing, an error that could not be computed).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace doe::cli {

inline std::string Fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

}  // namespace doe::cli
