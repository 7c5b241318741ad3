// The property tests' main: a fixed RapidCheck seed unless RC_PARAMS is set (runs are reproducible,
// as every other test here), then GoogleTest.
#include <cstdlib>

#include <gtest/gtest.h>

int main(int argc, char** argv) {
  // RapidCheck reads RC_PARAMS once, on first use: before any test.
  if (!std::getenv("RC_PARAMS")) ::setenv("RC_PARAMS", "seed=1", 1);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
