// Numbers as the reports print them: fixed decimals or per cent, "-" for an undefined value (NaN: a
// ratio of nothing, an error that could not be computed).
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

// A share in [0, 1] in per cent with one decimal ("12.3 %"), "-" when undefined.
inline std::string SharePercent(double share) { return std::isfinite(share) ? Fixed(100 * share, 1) + " %" : "-"; }

}  // namespace doe::cli
