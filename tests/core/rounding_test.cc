#include "core/rounding.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace doe {
namespace {

// Every value next to a rounding boundary (k + 0.5 and the floats either side of it), at integers
// and their neighbours, for pixel coordinates of either sign, gives std::lround's result.
TEST(RoundToInt, IsStdLroundNearEveryBoundary) {
  long checked = 0;
  for (int k = -5000; k <= 5000; ++k) {
    for (float centre : {static_cast<float>(k), static_cast<float>(k) + 0.5f}) {
      float v = centre;
      for (int step = 0; step < 3; ++step) v = std::nextafter(v, -std::numeric_limits<float>::infinity());
      for (int step = 0; step < 7; ++step, v = std::nextafter(v, std::numeric_limits<float>::infinity())) {
        ASSERT_EQ(RoundToInt(v), static_cast<int>(std::lround(v))) << "v = " << v;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 10001L * 2 * 7);
  // Large magnitudes, where float has no fraction left, and the switch to std::lround at 2^22.
  for (float v : {4194303.5f, 4194304.0f, -4194303.5f, 16777216.0f, -16777216.0f, 1.0e9f})
    EXPECT_EQ(RoundToInt(v), static_cast<int>(std::lround(v))) << "v = " << v;
}

}  // namespace
}  // namespace doe
