// std::lround for float pixel coordinates without the libm call it is (ReliableDepth and
// DepthRange call it for every keypoint and every track of doe+).
#pragma once

#include <cmath>

namespace doe {

// std::lround(v) as an int, bit for bit: for |v| < 2^22, v - trunc(v) is exact in float, so rounding
// half away from zero is trunc(v) plus one step where the fraction's magnitude is at least 0.5.
// Larger magnitudes, infinities and NaN go to std::lround (whose result is then only as defined as
// its conversion to int).
inline int RoundToInt(float v) {
  if (!(std::abs(v) < 4194304.0f)) return static_cast<int>(std::lround(v));
  const int i = static_cast<int>(v);
  const float fraction = v - static_cast<float>(i);
  return i + (fraction >= 0.5f ? 1 : 0) - (fraction <= -0.5f ? 1 : 0);
}

}  // namespace doe
