// A colour channel in [0, 255] as its 8-bit value, rounded as std::lround rounds it.
#pragma once

#include <cmath>
#include <cstdint>

namespace doe::sim {

// std::lround(v) without the libm call it was (1.2 % of a `doe run`): for v in [0, 256), v - trunc(v) is
// exact, so rounding half away from zero is trunc(v) + (fraction >= 0.5), std::lround's result bit for
// bit (tests/sim/embree_renderer_test.cc checks it against std::lround). Anything else (never produced:
// colours are clamped to [0, 1] before the scaling) still goes to std::lround.
inline uint8_t ChannelByte(float v) {
  if (!(v >= 0.0f && v < 256.0f)) return static_cast<uint8_t>(std::lround(v));
  const int i = static_cast<int>(v);
  return static_cast<uint8_t>(i + (v - static_cast<float>(i) >= 0.5f ? 1 : 0));
}

}  // namespace doe::sim
